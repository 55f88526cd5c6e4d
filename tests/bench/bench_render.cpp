// SPDX-License-Identifier: MIT
// Player render benchmarks: deform + draw + readback of the default head (and of a clone) per
// frame (OSMesa).
// Run with LP_NUM_THREADS=0 for the one-core figure (llvmpipe rasterises in the calling thread);
// unset it for llvmpipe's default (a rasteriser thread per CPU).
#include <benchmark/benchmark.h>
#include <time.h>

#include <chrono>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <optional>

#include "render_scene.hpp"

namespace {

void run_frames(benchmark::State& state, bool readback_bgr, bool deform, bool clone = false) {
    setenv("MESA_SHADER_CACHE_DISABLE", "true", 1);
    const int w = static_cast<int>(state.range(0));
    const int h = static_cast<int>(state.range(1));
    const int msaa = static_cast<int>(state.range(2));
    // The render LOD, as player_node draws the head by default (a clone's with its photo's fields).
    const bool lod = state.range(3) != 0;
    // The edge smoothing of the aliased picture (msaa 0), as player_node draws by default live.
    const bool smooth = state.range(4) != 0;
    const std::optional<player::Clone> person = clone ? bench::astronaut_clone() : std::nullopt;
    if (clone && !person) {
        state.SkipWithError("no " FAP_SHARED_DATA "/faces/astronaut.png");
        return;
    }
    const player::FaceMesh head = person ? person->head : player::make_default_head();
    const player::Deformer deformer(head);
    player::OffscreenRenderer renderer(w, h, msaa, smooth);
    bench::draw_as_player(renderer, head, deformer, lod, person);
    std::vector<float> pos(head.positions), nrm(head.normals);
    cv::Mat bgr;
    // llvmpipe compiles each shader variant at its first draw (tens of ms a program, once per
    // process in player_node): the first frames are drawn before the clock starts, and the first
    // one's time is reported apart.
    const auto t0 = std::chrono::steady_clock::now();
    renderer.draw(pos, nrm);
    state.counters["first_frame_ms"] =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count();
    for (int warm = 0; warm < 3; ++warm) {
        deformer.apply(bench::talking_frame(warm), pos, nrm);
        renderer.draw(pos, nrm);
    }
    int i = 0;
    // Process CPU time covers llvmpipe's worker threads, which the benchmark's CPU column misses.
    timespec cpu0{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu0);
    for (auto _ : state) {
        if (deform) {
            deformer.apply(bench::talking_frame(i++), pos, nrm);
        }
        renderer.draw(pos, nrm);
        if (readback_bgr) {
            renderer.read_bgr(bgr);
            benchmark::DoNotOptimize(bgr.data);
        } else {
            benchmark::DoNotOptimize(renderer.read_rgba().data());
        }
    }
    timespec cpu1{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu1);
    const double cpu_ms = static_cast<double>(cpu1.tv_sec - cpu0.tv_sec) * 1e3 +
                          static_cast<double>(cpu1.tv_nsec - cpu0.tv_nsec) * 1e-6;
    state.counters["process_cpu_ms"] = cpu_ms / static_cast<double>(state.iterations());
    state.SetItemsProcessed(state.iterations());
    const char* lp = std::getenv("LP_NUM_THREADS");
    state.counters["lp_threads"] = lp != nullptr ? std::atof(lp) : -1;  // -1: llvmpipe default
    state.counters["triangles"] = static_cast<double>(head.triangle_count());
    state.counters["drawn_triangles"] = static_cast<double>(renderer.drawn_triangle_count());
    state.counters["still_once"] = renderer.draws_still_once() ? 1 : 0;
}

/// The whole per-frame cost player_node pays before encoding: deform, draw, BGR readback.
void BM_Render_deform_draw_readback(benchmark::State& state) { run_frames(state, true, true); }
/// The same in clone mode: the head fitted to a photo, textured, lit once.
void BM_Render_clone_deform_draw_readback(benchmark::State& state) {
    run_frames(state, true, true, true);
}
/// Draw + glFinish only (static pose, RGBA buffer as is): the GL share of the frame.
void BM_Render_draw_only(benchmark::State& state) { run_frames(state, false, false); }

// lod:0 draws every triangle (--full-mesh), lod:1 the render LOD (player_node's default); smooth:1
// the edge smoothing (player_node's --msaa 0), smooth:0 the aliased picture.
BENCHMARK(BM_Render_deform_draw_readback)
        ->ArgNames({"w", "h", "msaa", "lod", "smooth"})
        ->Args({320, 240, 0, 1, 0})
        ->Args({640, 480, 0, 0, 0})
        ->Args({640, 480, 0, 1, 0})
        ->Args({1280, 720, 0, 1, 0})
        ->Args({640, 480, 0, 1, 1})
        ->Args({640, 480, 2, 1, 0})
        ->Args({640, 480, 4, 1, 0})
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
BENCHMARK(BM_Render_clone_deform_draw_readback)
        ->ArgNames({"w", "h", "msaa", "lod", "smooth"})
        ->Args({640, 480, 0, 0, 0})
        ->Args({640, 480, 0, 1, 0})
        ->Args({640, 480, 0, 1, 1})
        ->Args({640, 480, 2, 1, 0})
        ->Args({640, 480, 4, 1, 0})
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
BENCHMARK(BM_Render_draw_only)
        ->ArgNames({"w", "h", "msaa", "lod", "smooth"})
        ->Args({640, 480, 0, 1, 0})
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
