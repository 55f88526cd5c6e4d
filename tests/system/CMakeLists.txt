# SPDX-License-Identifier: MIT
# The system: tracker_node replays a real .fap onto DDS (coded and raw), player_node records it
# back; a late player gets the face from the intra packet its match forces.
fap_add_gtest(test_live_wire LABEL integration TIMEOUT 90 SOURCES test_live_wire.cpp
  LIBS fap::core nlohmann_json::nlohmann_json
  DEFINES FAP_PLAYER_NODE="$<TARGET_FILE:player_node>" FAP_TRACKER_NODE="$<TARGET_FILE:tracker_node>"
  DEPENDS player_node tracker_node)
target_include_directories(test_live_wire PRIVATE ${PROJECT_SOURCE_DIR}/tests/player_node)
