# SPDX-License-Identifier: MIT
# Google Benchmark programs (built when FAP_BUILD_BENCH=ON, never run by ctest). One block per area.

# --- FAP coder: encode/decode frames/s and the bits-per-frame table per real .fap file ---
add_executable(bench_codec bench_codec.cpp)
target_link_libraries(bench_codec PRIVATE fap::core benchmark::benchmark fap_warnings)
target_compile_definitions(bench_codec PRIVATE FAP_SHARED_DATA="${FAP_SHARED_DATA}")
