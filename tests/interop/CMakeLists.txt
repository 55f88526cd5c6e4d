# SPDX-License-Identifier: MIT
# Interop with another DDS vendor: an eProsima Fast DDS program built from idl/fapcast.idl by
# fastddsgen (no Cyclone code in it) reads tracker_node's topics and writes a player's. Built only
# where Fast DDS and fastddsgen are found (Debian: libfastrtps-dev fastddsgen; scripts/setup.sh
# installs them); elsewhere the suite is left out and CMake says so.
option(FAP_INTEROP_FASTDDS "Build the Fast DDS interop tests where Fast DDS and fastddsgen are found" ON)
if(NOT FAP_INTEROP_FASTDDS)
  return()
endif()
find_package(fastrtps QUIET)  # targets fastrtps and (through it) fastcdr
find_program(FAP_FASTDDSGEN fastddsgen)
if(NOT fastrtps_FOUND OR NOT FAP_FASTDDSGEN)
  message(STATUS "Fast DDS interop tests left out: libfastrtps-dev or fastddsgen not found")
  return()
endif()
message(STATUS "Fast DDS interop tests: Fast DDS ${fastrtps_VERSION}, ${FAP_FASTDDSGEN}")

# fastddsgen's C++ types and TopicDataTypes for the same IDL file idlc compiles for Cyclone.
set(gen ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen)
set(gen_files ${gen}/fapcast.cxx ${gen}/fapcast.h ${gen}/fapcastPubSubTypes.cxx ${gen}/fapcastPubSubTypes.h)
add_custom_command(OUTPUT ${gen_files}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
  COMMAND ${FAP_FASTDDSGEN} -replace -d ${gen} ${PROJECT_SOURCE_DIR}/idl/fapcast.idl
  DEPENDS ${PROJECT_SOURCE_DIR}/idl/fapcast.idl
  COMMENT "fastddsgen idl/fapcast.idl" VERBATIM)
add_library(fap_fastdds_types STATIC ${gen}/fapcast.cxx ${gen}/fapcastPubSubTypes.cxx)
target_include_directories(fap_fastdds_types SYSTEM PUBLIC ${gen})
target_link_libraries(fap_fastdds_types PUBLIC fastrtps)

add_executable(fastdds_peer fastdds_peer.cpp)
target_link_libraries(fastdds_peer PRIVATE fap_fastdds_types fap::core fap_warnings)

fap_add_gtest(test_interop_fastdds LABEL integration TIMEOUT 120
  SOURCES test_interop_fastdds.cpp
  LIBS fap::core nlohmann_json::nlohmann_json
  DEFINES FAP_FASTDDS_PEER="$<TARGET_FILE:fastdds_peer>" FAP_PLAYER_NODE="$<TARGET_FILE:player_node>"
          FAP_TRACKER_NODE="$<TARGET_FILE:tracker_node>"
          FAP_FASTDDS_PROFILE="${CMAKE_CURRENT_SOURCE_DIR}/fastdds_loopback.xml"
  DEPENDS fastdds_peer player_node tracker_node)
target_include_directories(test_interop_fastdds PRIVATE ${PROJECT_SOURCE_DIR}/tests/player_node)
