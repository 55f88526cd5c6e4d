# SPDX-License-Identifier: MIT
# fapcast: live face -> MPEG-4 FAPs -> Cyclone DDS -> animated, offscreen-rendered avatars.
cmake_minimum_required(VERSION 3.20)
project(fapcast VERSION 0.1.0 LANGUAGES C CXX)  # C: idlc's generated code is C

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# ccache (scripts/setup.sh installs it) when present: a second checkout or a branch switch
# recompiles only what changed. FAP_CCACHE=OFF builds without it.
option(FAP_CCACHE "Compile through ccache when it is installed" ON)
find_program(FAP_CCACHE_PROGRAM ccache)
if(FAP_CCACHE AND FAP_CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${FAP_CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${FAP_CCACHE_PROGRAM})
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(FAP_BUILD_TESTS "Build the gtest suites" ON)
option(FAP_BUILD_BENCH "Build the Google Benchmark programs" ON)
# Off locally so a new compiler's new warning does not block a build; CI turns it on.
option(FAP_WERROR "Treat warnings in fapcast's own code as errors" OFF)
option(FAP_FUZZ "Build libFuzzer targets (needs clang)" OFF)
set(FAP_SANITIZE "" CACHE STRING "Sanitizers to build with: empty, address,undefined or thread")

find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs videoio objdetect)
find_package(CycloneDDS 0.10 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Threads REQUIRED)
find_package(meshoptimizer 0.18 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMesa REQUIRED IMPORTED_TARGET osmesa)
# liblo: fap_bridge's OSC (the VMC protocol).
pkg_check_modules(liblo REQUIRED IMPORTED_TARGET liblo)

# Warnings for our own targets only (linked PRIVATE); generated IDL code never gets them.
add_library(fap_warnings INTERFACE)
target_compile_options(fap_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wnon-virtual-dtor -Wold-style-cast
  # GCC 12 at -O2/-O3 reports bogus -Wrestrict on std::string concatenation (GCC bug 105651).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>
  $<$<BOOL:${FAP_WERROR}>:-Werror>)

add_library(fap_sanitize INTERFACE)
if(FAP_SANITIZE)
  target_compile_options(fap_sanitize INTERFACE -fsanitize=${FAP_SANITIZE} -fno-omit-frame-pointer
                                                -fno-sanitize-recover=all)
  target_link_options(fap_sanitize INTERFACE -fsanitize=${FAP_SANITIZE})
endif()

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(player_node)
add_subdirectory(tracker_node)

if(FAP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  # Tests read real data from ../shared/data when it is there and skip cleanly when it is not.
  get_filename_component(FAP_SHARED_DATA_DEFAULT "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
  set(FAP_SHARED_DATA "${FAP_SHARED_DATA_DEFAULT}" CACHE PATH
      "Real test data (faces, .fap files, video); optional")
  set(FAP_TEST_DATA "${PROJECT_SOURCE_DIR}/tests/data")
  add_subdirectory(tests)
  add_subdirectory(tools/eval)
  add_subdirectory(tests/include_rules)
endif()
