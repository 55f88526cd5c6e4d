// SPDX-License-Identifier: MIT
// render_work: the frames tests/bench/render_work.sh counts the instructions of. Draws
// bench_render's talking animation as player_node would (deform, draw, BGR readback), every
// counted frame inside draw_frames(), which the script's callgrind collects alone: the build and
// the warm-up frames (llvmpipe compiles its shaders at the first draws) stay out.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <vector>

#include "render_scene.hpp"

namespace {

struct Scene {
    const player::Deformer& deformer;
    player::OffscreenRenderer& renderer;
    std::vector<float> positions, normals;
    cv::Mat bgr;
};

/// Frame `i` of the animation: deform, draw, BGR readback.
void draw_frame(Scene& s, int i) {
    s.deformer.apply(bench::talking_frame(i), s.positions, s.normals);
    s.renderer.draw(s.positions, s.normals);
    s.renderer.read_bgr(s.bgr);
}

/// Frames first .. first + count - 1. Not inlined: the script counts inside it.
[[gnu::noinline]] void draw_frames(Scene& s, int first, int count) {
    for (int i = first; i < first + count; ++i) {
        draw_frame(s, i);
    }
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
            "render_work: player frames (deform, draw, BGR readback) for "
            "tests/bench/render_work.sh to count under callgrind"};
    bool clone = false;
    int frames = 20;
    int width = 640, height = 480;
    app.add_flag("--clone", clone,
                 "Draw the astronaut clone (shared data) instead of the built-in head");
    app.add_option("--frames", frames, "Frames counted (after 4 not counted)")
            ->check(CLI::Range(1, 10000))
            ->capture_default_str();
    app.add_option("--width", width, "Picture width")
            ->check(CLI::Range(16, 4096))
            ->capture_default_str();
    app.add_option("--height", height, "Picture height")
            ->check(CLI::Range(16, 4096))
            ->capture_default_str();
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "render_work: usage error: %s\n", e.what());
        return 2;
    }
    const std::optional<player::Clone> person = clone ? bench::astronaut_clone() : std::nullopt;
    if (clone && !person) {
        std::fprintf(stderr, "render_work: skipped: no %s/faces/astronaut.png\n", FAP_SHARED_DATA);
        return 77;
    }
    const player::FaceMesh head = person ? person->head : player::make_default_head();
    const player::Deformer deformer(head);
    player::OffscreenRenderer renderer(width, height, 0);
    bench::draw_as_player(renderer, head, deformer, true, person);
    Scene scene{deformer, renderer, head.positions, head.normals, {}};
    constexpr int kWarmUp = 4;
    for (int i = 0; i < kWarmUp; ++i) {
        draw_frame(scene, i);
    }
    draw_frames(scene, kWarmUp, frames);
    std::printf("%zu triangles drawn a frame\n", renderer.drawn_triangle_count());
    return 0;
}
