# SPDX-License-Identifier: MIT
include(GoogleTest)
# Tests read real data from ../shared/data when it is there and skip cleanly when it is not.
get_filename_component(FAP_SHARED_DATA_DEFAULT "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
set(FAP_SHARED_DATA "${FAP_SHARED_DATA_DEFAULT}" CACHE PATH "Real test data (faces, .fap files, video); optional")
set(FAP_TEST_DATA "${CMAKE_CURRENT_SOURCE_DIR}/data")
# Header-only helpers any test may use (tests/support).
add_library(fap_test_support INTERFACE)
target_include_directories(fap_test_support INTERFACE support)

add_subdirectory(common)
add_subdirectory(player)
add_subdirectory(tools)
add_subdirectory(tracker)
add_subdirectory(transport)
add_subdirectory(fuzz)
if(FAP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
