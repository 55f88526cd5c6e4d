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
                      fap_warnings)
target_compile_definitions(test_common PRIVATE
  FAP_SHARED_DATA="${FAP_SHARED_DATA}" FAP_TEST_DATA="${FAP_TEST_DATA}"
  FAP_TOOL_PATH="$<TARGET_FILE:fap_tool>")
add_dependencies(test_common fap_tool)
gtest_discover_tests(test_common PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
