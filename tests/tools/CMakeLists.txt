# SPDX-License-Identifier: MIT
# Evaluation tools (built with the tests; used by test_tracker_node and scripts/demo.sh).
add_executable(eval_tracking eval_tracking.cpp)
target_link_libraries(eval_tracking PRIVATE fap::core fap::node CLI11::CLI11
                      nlohmann_json::nlohmann_json fap_warnings fap_sanitize)
add_executable(compare_fap compare_fap.cpp)
target_link_libraries(compare_fap PRIVATE fap::core fap::node CLI11::CLI11
                      nlohmann_json::nlohmann_json fap_warnings fap_sanitize)
add_executable(head_pose_fap head_pose_fap.cpp)
target_link_libraries(head_pose_fap PRIVATE fap::core fap::node CLI11::CLI11 fap_warnings
                      fap_sanitize)
