# SPDX-License-Identifier: MIT
# Transport tests: conversion unit tests, and real multi-process pub/sub over loopback.
add_executable(fap_transport_peer fap_transport_peer.cpp)
target_link_libraries(fap_transport_peer PRIVATE fap::transport fap_warnings)

# White-box: the conversion test includes common/transport/src and the generated IDL header.
add_executable(test_transport_unit test_sample_conversion.cpp)
target_include_directories(test_transport_unit PRIVATE ${PROJECT_SOURCE_DIR}/common/transport/src)
target_link_libraries(test_transport_unit PRIVATE fap::transport fap_idl GTest::gtest_main fap_warnings)
gtest_discover_tests(test_transport_unit PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)

add_executable(test_transport test_transport_loopback.cpp)
target_link_libraries(test_transport PRIVATE fap::transport GTest::gtest_main fap_warnings)
target_compile_definitions(test_transport PRIVATE
  FAP_TRANSPORT_PEER="$<TARGET_FILE:fap_transport_peer>" FAP_TEST_DATA="${FAP_TEST_DATA}")
add_dependencies(test_transport fap_transport_peer)
gtest_discover_tests(test_transport PROPERTIES LABELS integration TIMEOUT 60 DISCOVERY_TIMEOUT 30)
