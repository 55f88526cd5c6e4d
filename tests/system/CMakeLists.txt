# SPDX-License-Identifier: MIT
# The system: tracker_node replays a real .fap onto DDS (coded and raw), player_node records it
# back; a late player gets the face from the intra packet its match forces.
fap_add_gtest(test_live_wire LABEL integration TIMEOUT 90 SOURCES test_live_wire.cpp
  LIBS fap::core nlohmann_json::nlohmann_json
  DEFINES FAP_PLAYER_NODE="$<TARGET_FILE:player_node>" FAP_TRACKER_NODE="$<TARGET_FILE:tracker_node>"
  DEPENDS player_node tracker_node)
target_include_directories(test_live_wire PRIVATE ${PROJECT_SOURCE_DIR}/tests/player_node)

# Every program stopped by SIGINT/SIGTERM the way GNU timeout delivers them (twice at once): live
# runs commit complete outputs, offline ones leave nothing (FAP_SIGNAL_RUNS=20 for the full count).
fap_add_gtest(test_signal_runs LABEL integration TIMEOUT 120 SOURCES test_signal_runs.cpp
  LIBS fap::core nlohmann_json::nlohmann_json opencv_videoio
  DEFINES TRACKER_NODE_PATH="$<TARGET_FILE:tracker_node>" FAP_PLAYER_NODE="$<TARGET_FILE:player_node>"
          FAP_TRANSPORT_PEER="$<TARGET_FILE:fap_transport_peer>" FAP_TOOL_PATH="$<TARGET_FILE:fap_tool>"
          SIDE_BY_SIDE_PATH="$<TARGET_FILE:side_by_side>"
  DEPENDS tracker_node player_node fap_transport_peer fap_tool side_by_side)

# Watching a live player with real clients (ffprobe, ffmpeg, headless Chromium, 16 socket
# viewers) while tracker_node replays a .fap; --out - into ffprobe. Skips without the tools.
fap_add_gtest(test_live_view LABEL integration TIMEOUT 120 SOURCES test_live_view.cpp
  LIBS fap::core nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc
  DEFINES FAP_PLAYER_NODE="$<TARGET_FILE:player_node>" FAP_TRACKER_NODE="$<TARGET_FILE:tracker_node>"
  DEPENDS player_node tracker_node)
target_include_directories(test_live_view PRIVATE ${PROJECT_SOURCE_DIR}/tests/player_node)
