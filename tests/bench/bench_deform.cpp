// SPDX-License-Identifier: MIT
// Deformer cost per frame on the default head: FAP-driven positions, with and without normals.
#include <benchmark/benchmark.h>

#include <vector>

#include "player/deformer.hpp"
#include "player/head_model.hpp"
#include "player/render_lod.hpp"

namespace {

/// A busy frame: jaw, lips, lids, brows, cheeks, eyes and head all moving.
fap::FapFrame busy_frame(int i) {
    fap::FapFrame f;
    const int s = (i % 50) - 25;
    for (int n = 3; n <= 68; ++n) {
        const auto& info = fap::fap_info(n);
        if (info.unit == fap::FapuKind::AU) {
            f.set(n, s * 200);
        } else if (n != 47) {
            f.set(n, info.bidirectional ? s * 8 : (s + 25) * 8);
        }
    }
    return f;
}

void BM_Deform_DefaultHead(benchmark::State& state) {
    const player::FaceMesh mesh = player::make_default_head();
    const player::Deformer deformer(mesh);
    std::vector<float> pos(mesh.positions.size()), nrm(mesh.positions.size());
    const bool normals = state.range(0) != 0;
    std::vector<fap::FapFrame> frames;
    for (int i = 0; i < 50; ++i) {
        frames.push_back(busy_frame(i));
    }
    std::size_t k = 0;
    for (auto _ : state) {
        deformer.apply(frames[k++ % frames.size()], pos,
                       normals ? std::span<float>(nrm) : std::span<float>());
        benchmark::DoNotOptimize(pos.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(state.iterations());
    state.counters["vertices"] = static_cast<double>(mesh.vertex_count());
    state.counters["triangles"] = static_cast<double>(mesh.triangle_count());
}
BENCHMARK(BM_Deform_DefaultHead)->ArgName("normals")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_Deform_Construct(benchmark::State& state) {
    const player::FaceMesh mesh = player::make_default_head();
    for (auto _ : state) {
        player::Deformer d(mesh);
        benchmark::DoNotOptimize(&d);
    }
}
BENCHMARK(BM_Deform_Construct)->Unit(benchmark::kMillisecond);

/// What player_node computes once at start for the built-in head: the render LOD and its
/// still triangles.
void BM_DrawLists_DefaultHead(benchmark::State& state) {
    const player::FaceMesh mesh = player::make_default_head();
    const player::Deformer deformer(mesh);
    player::RenderLodStats stats;
    for (auto _ : state) {
        benchmark::DoNotOptimize(player::split_still(
                mesh, deformer, player::render_lod_indices(mesh, deformer, {}, &stats)));
    }
    state.counters["triangles_before"] = static_cast<double>(stats.triangles_before);
    state.counters["triangles_after"] = static_cast<double>(stats.triangles_after);
}
BENCHMARK(BM_DrawLists_DefaultHead)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
