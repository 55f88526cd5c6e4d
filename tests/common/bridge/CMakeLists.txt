# SPDX-License-Identifier: MIT
# fap_bridge run as a user runs it, against clients nobody here wrote: oscdump records what it
# sends, oscsendfile replays a recording into it (liblo-tools; the tests skip without them),
# tracker_node and player_node on loopback DDS at either end.
fap_add_gtest(test_fap_bridge LABEL integration SOURCES test_fap_bridge.cpp
  LIBS fap::core fap::avatar
  DEFINES FAP_BRIDGE_PATH="$<TARGET_FILE:fap_bridge>" TRACKER_NODE_PATH="$<TARGET_FILE:tracker_node>"
          PLAYER_NODE_PATH="$<TARGET_FILE:player_node>"
  DEPENDS fap_bridge tracker_node player_node TIMEOUT 120)

# bridge_app (white box: it sees app/src): the bundles of one frame.
fap_add_gtest(test_bridge_app LABEL unit SOURCES app/test_bridge_app.cpp
  LIBS bridge::app fap::avatar fap::core PkgConfig::liblo)
target_include_directories(test_bridge_app PRIVATE ${PROJECT_SOURCE_DIR}/common/bridge/app/src)

# The round trip on a face tracked from franck.webm (tracking 500 frames first: slow).
fap_add_gtest(test_fap_bridge_franck LABEL slow SOURCES test_fap_bridge_franck.cpp
  LIBS fap::core fap::avatar
  DEFINES FAP_BRIDGE_PATH="$<TARGET_FILE:fap_bridge>" TRACKER_NODE_PATH="$<TARGET_FILE:tracker_node>"
  DEPENDS fap_bridge tracker_node TIMEOUT 300)

# fap_arkit_head's glTF through the Khronos validator (npm gltf-validator in .cache/npm:
# scripts/fetch_gltf_validator.sh; skipped without it).
fap_add_gtest(test_arkit_head LABEL integration SOURCES test_arkit_head.cpp
  LIBS fap::core fap::avatar player::asset nlohmann_json::nlohmann_json
  DEFINES FAP_ARKIT_HEAD_PATH="$<TARGET_FILE:fap_arkit_head>"
          FAP_NPM_CACHE="${PROJECT_SOURCE_DIR}/.cache/npm"
          FAP_VALIDATE_JS="${CMAKE_CURRENT_SOURCE_DIR}/validate_gltf.js"
  DEPENDS fap_arkit_head TIMEOUT 120)
