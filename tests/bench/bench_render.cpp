// SPDX-License-Identifier: MIT
// Player render benchmarks: deform + draw + readback of the default head (and of a clone) per
// frame (OSMesa).
// Run with LP_NUM_THREADS=0 for the one-core figure (llvmpipe rasterises in the calling thread);
// unset it for llvmpipe's default (a rasteriser thread per CPU).
#include <benchmark/benchmark.h>
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "fap/fap_frame.hpp"
#include "fap/texture_points.hpp"
#include "player/clone.hpp"
#include "player/deformer.hpp"
#include "player/head_model.hpp"
#include "player/offscreen_renderer.hpp"
#include "player/render_lod.hpp"

namespace {

/// A talking-ish frame: jaw, lips, brows and a blink that change with `i`.
fap::FapFrame frame_at(int i) {
    fap::FapFrame f;
    const double t = i * 0.2;
    f.set(3, static_cast<std::int32_t>(200 + 200 * std::sin(t)));
    f.set(4, static_cast<std::int32_t>(-80 * (1 + std::sin(t))));
    f.set(5, static_cast<std::int32_t>(-150 * (1 + std::sin(t))));
    f.set(31, static_cast<std::int32_t>(150 * std::sin(0.5 * t)));
    f.set(32, static_cast<std::int32_t>(150 * std::sin(0.5 * t)));
    f.set(19, i % 40 < 3 ? 1000 : 0);
    f.set(20, i % 40 < 3 ? 1000 : 0);
    f.set(48, static_cast<std::int32_t>(4000 * std::sin(0.3 * t)));
    return f;
}

/// The clone of the astronaut photo (shared data), or nullopt when the data is absent.
std::optional<player::Clone> astronaut_clone() {
    const cv::Mat photo = cv::imread(FAP_SHARED_DATA "/faces/astronaut.png", cv::IMREAD_COLOR);
    if (photo.empty()) {
        return std::nullopt;
    }
    return player::make_clone(player::make_default_head(), photo,
                              fap::read_texture_points(FAP_TEST_DATA "/astronaut_points.json"));
}

void run_frames(benchmark::State& state, bool readback_bgr, bool deform, bool clone = false) {
    setenv("MESA_SHADER_CACHE_DISABLE", "true", 1);
    const int w = static_cast<int>(state.range(0));
    const int h = static_cast<int>(state.range(1));
    const int msaa = static_cast<int>(state.range(2));
    // The render LOD, as player_node draws the built-in head by default (never a clone).
    const bool lod = state.range(3) != 0;
    const std::optional<player::Clone> person = clone ? astronaut_clone() : std::nullopt;
    if (clone && !person) {
        state.SkipWithError("no " FAP_SHARED_DATA "/faces/astronaut.png");
        return;
    }
    const player::FaceMesh head = person ? person->head : player::make_default_head();
    const player::Deformer deformer(head);
    player::OffscreenRenderer renderer(w, h, msaa);
    renderer.set_mesh(head);
    // As player_node draws: the still triangles (shoulders) once when they cover enough.
    const player::DrawLists lists = player::split_still(
            head, deformer, lod ? player::render_lod_indices(head, deformer) : head.indices);
    renderer.set_draw_indices(lists.moving, lists.still);
    if (person) {
        renderer.set_texture(person->texture.binding());
    }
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
        deformer.apply(frame_at(warm), pos, nrm);
        renderer.draw(pos, nrm);
    }
    int i = 0;
    // Process CPU time covers llvmpipe's worker threads, which the benchmark's CPU column misses.
    timespec cpu0{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu0);
    for (auto _ : state) {
        if (deform) {
            deformer.apply(frame_at(i++), pos, nrm);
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

// lod:0 draws every triangle (--full-mesh), lod:1 the render LOD (player_node's default).
BENCHMARK(BM_Render_deform_draw_readback)
        ->ArgNames({"w", "h", "msaa", "lod"})
        ->Args({320, 240, 0, 1})
        ->Args({640, 480, 0, 0})
        ->Args({640, 480, 0, 1})
        ->Args({1280, 720, 0, 1})
        ->Args({640, 480, 4, 1})
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
BENCHMARK(BM_Render_clone_deform_draw_readback)
        ->ArgNames({"w", "h", "msaa", "lod"})
        ->Args({640, 480, 0, 0})
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
BENCHMARK(BM_Render_draw_only)
        ->ArgNames({"w", "h", "msaa", "lod"})
        ->Args({640, 480, 0, 1})
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
