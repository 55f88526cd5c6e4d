# SPDX-License-Identifier: MIT
# fap_transport: the conversion unit tests (white box: they see common/transport/src and the
# generated IDL header), and real multi-process pub/sub over loopback.
add_executable(fap_transport_peer fap_transport_peer.cpp)
target_link_libraries(fap_transport_peer PRIVATE fap::transport nlohmann_json::nlohmann_json fap_warnings)

fap_add_gtest(test_fap_transport LABEL unit SOURCES test_fap_transport.cpp
  LIBS fap::transport fap_idl)
target_include_directories(test_fap_transport PRIVATE ${PROJECT_SOURCE_DIR}/common/transport/src)

fap_add_gtest(test_transport_loopback LABEL integration TIMEOUT 60
  SOURCES test_transport_loopback.cpp LIBS fap::transport
  DEFINES FAP_TRANSPORT_PEER="$<TARGET_FILE:fap_transport_peer>" DEPENDS fap_transport_peer)

# DDS Security (--secure): real secure/plain/forged peers and both programs; makes its PKI with
# scripts/make_security.sh and skips without openssl or Cyclone's security plugins. RUN_SERIAL:
# the handshakes and the 6 s windows are timed; beside the heavy suites under ctest -j2 on 2 cores
# one run missed its window.
fap_add_gtest(test_transport_secure LABEL integration TIMEOUT 90 RUN_SERIAL
  SOURCES test_transport_secure.cpp LIBS fap::transport ${CMAKE_DL_LIBS}
  DEFINES FAP_TRANSPORT_PEER="$<TARGET_FILE:fap_transport_peer>"
          FAP_PLAYER_NODE="$<TARGET_FILE:player_node>" FAP_TRACKER_NODE="$<TARGET_FILE:tracker_node>"
          FAP_MAKE_SECURITY="${PROJECT_SOURCE_DIR}/scripts/make_security.sh"
  DEPENDS fap_transport_peer player_node tracker_node)

# Multi-party: 4 sender and 4 player processes (raw and coded), every player counts every face.
fap_add_gtest(test_multi_party LABEL integration TIMEOUT 60 SOURCES test_multi_party.cpp
  LIBS nlohmann_json::nlohmann_json
  DEFINES FAP_TRANSPORT_PEER="$<TARGET_FILE:fap_transport_peer>" DEPENDS fap_transport_peer)

# Two hosts: sender and players in two network namespaces over a veth pair, then 5 % loss
# (scripts/two_hosts.sh --short; root only, exit 77 = skipped). Serial: its loss runs are timed.
add_test(NAME TwoHosts.short_run_over_a_lossy_veth
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/two_hosts.sh --short --build ${PROJECT_BINARY_DIR})
set_tests_properties(TwoHosts.short_run_over_a_lossy_veth PROPERTIES LABELS integration
  SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 120)
