# SPDX-License-Identifier: MIT
# Player tests, one executable per area.

# --- test_player_model: default head, deformer, expression tables, glTF I/O ---
add_executable(test_player_model test_player_model.cpp)
target_link_libraries(test_player_model PRIVATE player::deform player::asset GTest::gtest_main
                      fap_warnings)
target_compile_definitions(test_player_model PRIVATE FAP_SHARED_DATA="${FAP_SHARED_DATA}")
gtest_discover_tests(test_player_model PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
