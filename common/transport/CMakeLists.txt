# SPDX-License-Identifier: MIT
# fap_transport: thin RAII adapter from fapcast's types to Cyclone DDS's C API (no dds_* in headers).
add_library(fap_transport STATIC
  src/dds_entity.cpp
  src/participant.cpp
  src/security.cpp
  src/endpoint.cpp
  src/sample_conversion.cpp
  src/fap_stream.cpp
  src/face_description.cpp
  src/coded_stream.cpp
  src/stream_waitset.cpp
)
add_library(fap::transport ALIAS fap_transport)
# libcrypto (Debian libssl-dev): the --secure identity's key, certificate and CA checked up front.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_include_directories(fap_transport PUBLIC include PRIVATE src)
target_link_libraries(fap_transport
  PUBLIC fap::core fap_sanitize
  PRIVATE fap_idl CycloneDDS::ddsc OpenSSL::Crypto Threads::Threads fap_warnings)
