# SPDX-License-Identifier: MIT
# Tracker tests, one executable per area.

# --- test_tracker_node: tracker_node options, adapters, the built binary, eval/compare tools ---
add_executable(test_tracker_node test_tracker_node.cpp)
target_link_libraries(test_tracker_node PRIVATE tracker_node_app tracker::core fap::core fap::transport
                      opencv_imgcodecs opencv_imgproc opencv_videoio nlohmann_json::nlohmann_json
                      GTest::gtest_main fap_warnings)
target_compile_definitions(test_tracker_node PRIVATE
  FAP_SHARED_DATA="${FAP_SHARED_DATA}"
  TRACKER_NODE_PATH="$<TARGET_FILE:tracker_node>"
  EVAL_TRACKING_PATH="$<TARGET_FILE:eval_tracking>"
  COMPARE_FAP_PATH="$<TARGET_FILE:compare_fap>")
add_dependencies(test_tracker_node tracker_node eval_tracking compare_fap)
gtest_discover_tests(test_tracker_node PROPERTIES LABELS integration DISCOVERY_TIMEOUT 30)

# --- test_tracker_core: stages, FaceTracker on synthetic faces, to_faps, init boxes, franck ---
add_executable(test_tracker_core test_tracker_core.cpp)
target_link_libraries(test_tracker_core PRIVATE tracker::core fap::core opencv_imgproc
                      opencv_videoio GTest::gtest_main fap_warnings)
target_compile_definitions(test_tracker_core PRIVATE FAP_SHARED_DATA="${FAP_SHARED_DATA}")
gtest_discover_tests(test_tracker_core PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
# eval_franck: developer harness, per-feature errors against the FG-NET GT (not run by ctest).
add_executable(eval_franck eval_franck.cpp)
target_link_libraries(eval_franck PRIVATE tracker::core fap::core opencv_imgcodecs opencv_imgproc opencv_videoio
                      fap_warnings)
