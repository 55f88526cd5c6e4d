# SPDX-License-Identifier: MIT
# The tests mirror the code: one unit-test executable per library (test_<library>, label unit) in
# the folder of that library's path, integration suites that run the built programs (label
# integration), and runs of the evaluation harnesses (tools/eval, label slow).
include(GoogleTest)
# Header-only helpers any test may use (tests/support): a temporary folder per test, a DDS domain
# and a config of the test's own, running a command.
add_library(fap_test_support INTERFACE)
target_include_directories(fap_test_support INTERFACE support)

# fap_add_gtest(<name> LABEL unit|integration SOURCES ... LIBS ... [DEFINES ...] [DEPENDS ...]
#               [ENVIRONMENT ...] [TIMEOUT s] [RUN_SERIAL])
# One gtest executable, its tests discovered into ctest with the label (and the environment every
# rendering test needs: no shader cache in $HOME, one llvmpipe thread).
function(fap_add_gtest name)
  cmake_parse_arguments(T "RUN_SERIAL" "LABEL;TIMEOUT" "SOURCES;LIBS;DEFINES;DEPENDS;ENVIRONMENT" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main fap_test_support fap_warnings)
  target_compile_definitions(${name} PRIVATE FAP_SHARED_DATA="${FAP_SHARED_DATA}"
                             FAP_TEST_DATA="${FAP_TEST_DATA}" ${T_DEFINES})
  if(T_DEPENDS)
    add_dependencies(${name} ${T_DEPENDS})
  endif()
  set(props LABELS ${T_LABEL}
      ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true;LP_NUM_THREADS=1;${T_ENVIRONMENT}")
  if(T_TIMEOUT)
    list(APPEND props TIMEOUT ${T_TIMEOUT})
  endif()
  if(T_RUN_SERIAL)
    list(APPEND props RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${name} PROPERTIES ${props} DISCOVERY_TIMEOUT 30)
endfunction()

add_subdirectory(common)
add_subdirectory(player_node)
add_subdirectory(tracker_node)
add_subdirectory(system)
add_subdirectory(fuzz)
add_subdirectory(interop)
if(FAP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
