# SPDX-License-Identifier: MIT
# Fuzz targets: one LLVMFuzzerTestOneInput per parser, each checking that parser's contract
# (parses or throws the documented error; what parses round-trips through its writer). Built twice:
#  - in every build, with that build's compiler, as replay_<target> (replay_main.cpp instead of
#    libFuzzer): ctest fuzz_regressions.<target> (label unit) feeds it the seeds in
#    corpus/<target>/ and every crasher kept in tests/data/fuzz_regressions/<target>/;
#  - with FAP_FUZZ=ON (clang) as the libFuzzer program <target>, which scripts/fuzz.sh builds into
#    build-fuzz/ and runs for a bounded time each (README, "Fuzzing"). By hand:
#      CC=clang CXX=clang++ cmake -S . -B build-fuzz -DFAP_FUZZ=ON -DFAP_SANITIZE=address,undefined
#      cmake --build build-fuzz --target fuzz_gltf && build-fuzz/bin/fuzz_gltf CORPUS tests/fuzz/corpus/fuzz_gltf
if(FAP_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FAP_FUZZ=ON needs clang (CXX=clang++), found ${CMAKE_CXX_COMPILER_ID}")
endif()

function(add_fuzz_target name)  # ARGN: the libraries holding the parser
  add_executable(replay_${name} ${name}.cpp replay_main.cpp)
  target_link_libraries(replay_${name} PRIVATE ${ARGN} fap_warnings)
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  file(GLOB kept CONFIGURE_DEPENDS ${FAP_TEST_DATA}/fuzz_regressions/${name}/*)
  if(kept)
    list(APPEND inputs ${FAP_TEST_DATA}/fuzz_regressions/${name})
  endif()
  add_test(NAME fuzz_regressions.${name} COMMAND replay_${name} ${inputs})
  set_tests_properties(fuzz_regressions.${name} PROPERTIES LABELS unit TIMEOUT 120)
  if(FAP_FUZZ)
    add_executable(${name} ${name}.cpp)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${name} PRIVATE ${ARGN} fap_warnings)
  endif()
endfunction()

add_fuzz_target(fuzz_fap_reader fap::core)
add_fuzz_target(fuzz_fap_codec fap::core)
add_fuzz_target(fuzz_init_boxes tracker::core fap::core)
add_fuzz_target(fuzz_texture_points fap::core)
add_fuzz_target(fuzz_gltf player::asset fap::core)

if(FAP_FUZZ)
  # Instrument the parsers themselves (nlohmann_json's parser is compiled into them), not only the
  # harnesses, so libFuzzer sees their branches. tinygltf is Debian's shared library: not seen.
  foreach(lib fap_core tracker_core player_model player_asset)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  endforeach()
endif()
