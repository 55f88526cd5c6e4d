# SPDX-License-Identifier: MIT
# libFuzzer targets (FAP_FUZZ=ON with clang; never run by ctest):
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DFAP_FUZZ=ON && cmake --build build-fuzz --target fuzz_fap_reader
#   build-fuzz/bin/fuzz_fap_reader -max_total_time=60 ../shared/data/fap/*/
#   build-fuzz/bin/fuzz_fap_codec -max_total_time=60 CORPUS/   (seed it with .fapc streams)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FAP_FUZZ=ON needs clang (CXX=clang++), found ${CMAKE_CXX_COMPILER_ID}")
endif()
add_executable(fuzz_fap_reader fuzz_fap_reader.cpp)
target_compile_options(fuzz_fap_reader PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(fuzz_fap_reader PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_fap_reader PRIVATE fap::core fap_warnings)
add_executable(fuzz_fap_codec fuzz_fap_codec.cpp)
target_compile_options(fuzz_fap_codec PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(fuzz_fap_codec PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_fap_codec PRIVATE fap::core fap_warnings)
# Instrument the reader and the coder themselves, not only the harnesses, so libFuzzer sees
# their branches.
target_compile_options(fap_core PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
