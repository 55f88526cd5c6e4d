# SPDX-License-Identifier: MIT
# Transport tests: conversion unit tests, and real multi-process pub/sub over loopback.
add_executable(fap_transport_peer fap_transport_peer.cpp)
target_link_libraries(fap_transport_peer PRIVATE fap::transport nlohmann_json::nlohmann_json fap_warnings)

# White-box: the conversion test includes common/transport/src and the generated IDL header.
add_executable(test_transport_unit test_sample_conversion.cpp)
target_include_directories(test_transport_unit PRIVATE ${PROJECT_SOURCE_DIR}/common/transport/src)
target_link_libraries(test_transport_unit PRIVATE fap::transport fap_idl GTest::gtest_main fap_warnings)
gtest_discover_tests(test_transport_unit PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)

add_executable(test_transport test_transport_loopback.cpp)
target_link_libraries(test_transport PRIVATE fap::transport GTest::gtest_main fap_test_support
  fap_warnings)
target_compile_definitions(test_transport PRIVATE
  FAP_TRANSPORT_PEER="$<TARGET_FILE:fap_transport_peer>" FAP_TEST_DATA="${FAP_TEST_DATA}")
add_dependencies(test_transport fap_transport_peer)
gtest_discover_tests(test_transport PROPERTIES LABELS integration TIMEOUT 60 DISCOVERY_TIMEOUT 30)

# DDS Security (--secure): real secure/plain/forged peers and both nodes; makes its PKI with
# scripts/make_security.sh and skips without openssl or Cyclone's security plugins.
add_executable(test_transport_secure test_transport_secure.cpp)
target_link_libraries(test_transport_secure PRIVATE fap::transport GTest::gtest_main ${CMAKE_DL_LIBS}
  fap_test_support fap_warnings)
target_compile_definitions(test_transport_secure PRIVATE
  FAP_TRANSPORT_PEER="$<TARGET_FILE:fap_transport_peer>"
  FAP_PLAYER_NODE="$<TARGET_FILE:player_node>" FAP_TRACKER_NODE="$<TARGET_FILE:tracker_node>"
  FAP_MAKE_SECURITY="${PROJECT_SOURCE_DIR}/scripts/make_security.sh"
  FAP_SHARED_DATA="${FAP_SHARED_DATA}")
add_dependencies(test_transport_secure fap_transport_peer player_node tracker_node)
# RUN_SERIAL: the handshakes and the 6 s windows are timed; beside the heavy suites under
# ctest -j2 on 2 cores one run missed its window.
gtest_discover_tests(test_transport_secure PROPERTIES LABELS integration TIMEOUT 90 RUN_SERIAL TRUE
  DISCOVERY_TIMEOUT 30)

# Multi-party: 4 sender and 4 player processes (raw and coded), every player counts every face.
add_executable(test_multi_party test_multi_party.cpp)
target_link_libraries(test_multi_party PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main
  fap_test_support fap_warnings)
target_compile_definitions(test_multi_party PRIVATE
  FAP_TRANSPORT_PEER="$<TARGET_FILE:fap_transport_peer>")
add_dependencies(test_multi_party fap_transport_peer)
gtest_discover_tests(test_multi_party PROPERTIES LABELS integration TIMEOUT 60 DISCOVERY_TIMEOUT 30)

# Two hosts: sender and players in two network namespaces over a veth pair, then 5 % loss
# (scripts/two_hosts.sh --short; root only, exit 77 = skipped). Serial: its loss runs are timed.
add_test(NAME TwoHosts.short_run_over_a_lossy_veth
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/two_hosts.sh --short --build ${PROJECT_BINARY_DIR})
set_tests_properties(TwoHosts.short_run_over_a_lossy_veth PROPERTIES LABELS integration
  SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 120)
