# SPDX-License-Identifier: MIT
# Google Benchmark programs (built when FAP_BUILD_BENCH=ON, never run by ctest). One block per area.

# --- player render: deform + draw + readback per frame (OSMesa) ---
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE player::render_osmesa player::lod player::clone
                      opencv_imgcodecs benchmark::benchmark fap_warnings)
target_compile_definitions(bench_render PRIVATE FAP_SHARED_DATA="${FAP_SHARED_DATA}"
                           FAP_TEST_DATA="${FAP_TEST_DATA}")

# --- tracker core: FaceTracker::track per frame over real franck frames (one core) ---
add_executable(bench_tracker bench_tracker.cpp)
target_link_libraries(bench_tracker PRIVATE tracker::core opencv_imgproc opencv_videoio
                      benchmark::benchmark fap_warnings)
target_compile_definitions(bench_tracker PRIVATE FAP_SHARED_DATA="${FAP_SHARED_DATA}")

# --- FAP coder: encode/decode frames/s and the bits-per-frame table per real .fap file ---
add_executable(bench_codec bench_codec.cpp)
target_link_libraries(bench_codec PRIVATE fap::core benchmark::benchmark fap_warnings)
target_compile_definitions(bench_codec PRIVATE FAP_SHARED_DATA="${FAP_SHARED_DATA}")

# --- transport: ping-pong latency (p50/p99) and throughput between two processes on lo ---
add_executable(bench_transport_peer bench_transport_peer.cpp)
target_link_libraries(bench_transport_peer PRIVATE fap::transport fap_warnings)
add_executable(bench_transport bench_transport.cpp)
target_include_directories(bench_transport PRIVATE ${PROJECT_SOURCE_DIR}/tests/common/transport)
target_link_libraries(bench_transport PRIVATE fap::transport benchmark::benchmark fap_test_support
  fap_warnings)
target_compile_definitions(bench_transport PRIVATE
  BENCH_TRANSPORT_PEER="$<TARGET_FILE:bench_transport_peer>")
add_dependencies(bench_transport bench_transport_peer)

# --- player deform: Deformer::apply per frame on the default head (with / without normals) ---
add_executable(bench_deform bench_deform.cpp)
target_link_libraries(bench_deform PRIVATE player::lod benchmark::benchmark fap_warnings)

# --- transport security: latency and bytes on lo per frame at 25 fps, plain vs --secure
#     (run by tests/bench/security_cost.sh) ---
add_executable(bench_security bench_security.cpp)
target_link_libraries(bench_security PRIVATE fap::transport fap_warnings)

# --- player render work: instructions per frame under callgrind (run by tests/bench/render_work.sh) ---
add_executable(render_work render_work.cpp)
target_link_libraries(render_work PRIVATE player::render_osmesa player::lod player::clone
                      opencv_imgcodecs CLI11::CLI11 fap_warnings)
target_compile_definitions(render_work PRIVATE FAP_SHARED_DATA="${FAP_SHARED_DATA}"
                           FAP_TEST_DATA="${FAP_TEST_DATA}")
