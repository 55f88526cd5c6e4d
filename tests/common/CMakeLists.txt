# SPDX-License-Identifier: MIT
add_executable(test_common
  test_fap_table.cpp
  test_feature_points.cpp
  test_fapu.cpp
  test_fap_frame.cpp
  test_fap_file.cpp
  test_fap_codec.cpp
  test_stream_coding.cpp
  test_texture_points.cpp
  test_atomic_output.cpp
  test_node_plumbing.cpp
)
target_link_libraries(test_common PRIVATE fap::core fap::node nlohmann_json::nlohmann_json GTest::gtest_main
                      fap_test_support fap_warnings)
target_compile_definitions(test_common PRIVATE
  FAP_SHARED_DATA="${FAP_SHARED_DATA}" FAP_TEST_DATA="${FAP_TEST_DATA}"
  FAP_TOOL_PATH="$<TARGET_FILE:fap_tool>")
add_dependencies(test_common fap_tool)
gtest_discover_tests(test_common PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)

# The demo's media tools (fap_tool plot, side_by_side) and the video writer they share with the nodes.
add_executable(test_demo_tools test_demo_tools.cpp)
target_link_libraries(test_demo_tools PRIVATE fap::core fap::media opencv_imgcodecs opencv_imgproc
                      GTest::gtest_main fap_test_support fap_warnings)
target_compile_definitions(test_demo_tools PRIVATE
  FAP_TOOL_PATH="$<TARGET_FILE:fap_tool>" SIDE_BY_SIDE_PATH="$<TARGET_FILE:side_by_side>")
add_dependencies(test_demo_tools fap_tool side_by_side)
gtest_discover_tests(test_demo_tools PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)

# --- test_signal_runs: every program stopped by SIGINT/SIGTERM the way GNU timeout delivers them
# (twice at once); live runs commit complete outputs, offline ones leave nothing (integration;
# FAP_SIGNAL_RUNS=20 for the full count) ---
add_executable(test_signal_runs test_signal_runs.cpp)
target_link_libraries(test_signal_runs PRIVATE fap::core nlohmann_json::nlohmann_json opencv_videoio
                      GTest::gtest_main fap_test_support fap_warnings)
target_compile_definitions(test_signal_runs PRIVATE
  FAP_SHARED_DATA="${FAP_SHARED_DATA}" FAP_TEST_DATA="${FAP_TEST_DATA}"
  TRACKER_NODE_PATH="$<TARGET_FILE:tracker_node>" FAP_PLAYER_NODE="$<TARGET_FILE:player_node>"
  FAP_TRANSPORT_PEER="$<TARGET_FILE:fap_transport_peer>" FAP_TOOL_PATH="$<TARGET_FILE:fap_tool>"
  SIDE_BY_SIDE_PATH="$<TARGET_FILE:side_by_side>")
add_dependencies(test_signal_runs tracker_node player_node fap_transport_peer fap_tool side_by_side)
gtest_discover_tests(test_signal_runs PROPERTIES LABELS integration TIMEOUT 120
  ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true;LP_NUM_THREADS=1" DISCOVERY_TIMEOUT 30)
