// SPDX-License-Identifier: MIT
// run_player: the offline loop (read .fap, deform, render, write frames), --export-model, and what
// the offline and the live loop (run_live.cpp) share: the scene, the stats and their JSON.
#include "player/player_app.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/fap_file.hpp"
#include "fap/media/video_check.hpp"
#include "fap/run_files.hpp"
#include "fap/texture_points.hpp"
#include "frame_sink.hpp"
#include "player/clone.hpp"
#include "player/deformer.hpp"
#include "player/gltf_io.hpp"
#include "player/head_model.hpp"
#include "player/renderer.hpp"
#include "player_run.hpp"

namespace player {
namespace fs = std::filesystem;
namespace {

/// A one-line bar on a terminal, redrawn at most ~50 times per run.
class Progress {
public:
    Progress(std::ostream& log, bool enabled, int total)
        : log_(log), on_(enabled && ::isatty(STDERR_FILENO) != 0), total_(total) {}
    void update(int done) {
        if (!on_ || total_ <= 0) {
            return;
        }
        const int step = std::max(1, total_ / 50);
        if (done % step != 0 && done != total_) {
            return;
        }
        constexpr int kWidth = 30;
        const int filled = done * kWidth / total_;
        log_ << "\rrendering [" << std::string(static_cast<std::size_t>(filled), '#')
             << std::string(static_cast<std::size_t>(kWidth - filled), '.') << "] " << done << "/"
             << total_ << (done == total_ ? "\n" : "") << std::flush;
    }

private:
    std::ostream& log_;
    bool on_;
    int total_;
};

// The width and height a PNG or JPEG header declares, read before decoding (a 1 MB PNG can
// declare 30000x30000, 2.7 GB decoded); {0, 0} for other formats or an unreadable header.
std::pair<long, long> image_header_size(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::vector<unsigned char> b(64 * 1024);
    in.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(b.size()));
    b.resize(static_cast<std::size_t>(in.gcount()));
    const auto be = [&b](std::size_t at, int n) {
        long v = 0;
        for (int k = 0; k < n; ++k) {
            v = v * 256 + b[at + static_cast<std::size_t>(k)];
        }
        return v;
    };
    static constexpr unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (b.size() >= 24 && std::equal(kPng, kPng + 8, b.begin())) {
        return {be(16, 4), be(20, 4)};
    }
    if (b.size() >= 4 && b[0] == 0xff && b[1] == 0xd8) {  // JPEG: walk the markers to a SOFn
        for (std::size_t at = 2; at + 9 < b.size() && b[at] == 0xff;) {
            const unsigned char m = b[at + 1];
            if (m >= 0xc0 && m <= 0xcf && m != 0xc4 && m != 0xc8 && m != 0xcc) {
                return {be(at + 7, 2), be(at + 5, 2)};
            }
            at += 2 + static_cast<std::size_t>(be(at + 2, 2));
        }
    }
    return {0, 0};
}

void require_texture_size(const fs::path& path) {
    constexpr long kMaxSide = 8192;
    const auto [w, h] = image_header_size(path);
    if (w > kMaxSide || h > kMaxSide) {
        throw fap::InputError("--texture '" + path.string() + "': " + std::to_string(w) + "x" +
                              std::to_string(h) + " pixels, expected at most " +
                              std::to_string(kMaxSide) + " on a side");
    }
}
/// The head to animate: --model or the built-in one, fitted to the --texture photo in clone mode
/// (the photo then goes to `clone`).
FaceMesh scene_head(const PlayerOptions& o, std::optional<CloneTexture>& clone) {
    FaceMesh head = o.model.empty() ? make_default_head() : load_gltf(o.model);
    if (o.texture.empty()) {
        return head;
    }
    require_texture_size(o.texture);
    const cv::Mat photo = cv::imread(o.texture.string(), cv::IMREAD_COLOR);
    if (photo.empty()) {
        throw fap::InputError("--texture '" + o.texture.string() + "': cannot read it as an image");
    }
    Clone fitted = make_clone(head, photo, fap::read_texture_points(o.texture_points));
    clone = std::move(fitted.texture);
    return std::move(fitted.head);
}

std::string format_stats(const PlayerOptions& o, const RenderStats& s) {
    nlohmann::ordered_json j;
    j["fap_file"] = o.fap_file.string();
    j["out"] = o.out.string();
    j["width"] = o.width;
    j["height"] = o.height;
    j["msaa"] = o.msaa;
    j["frames"] = s.frames;
    j["frames_repeated"] = s.frames_repeated;
    if (o.live) {
        j["samples_received"] = s.samples_received;
        j["samples_malformed"] = s.samples_malformed;
        j["samples_clamped"] = s.samples_clamped;
        j["faces_with_several_writers"] = s.faces_with_several_writers;
        j["frames_decoded"] = s.frames_decoded;
        j["frames_lost"] = s.frames_lost;
        j["latency_ms"] = {{"median", s.latency_ms.median},
                           {"p99", s.latency_ms.p99},
                           {"max", s.latency_ms.max},
                           {"count", s.latency_ms.count}};
        nlohmann::ordered_json faces = nlohmann::ordered_json::object();
        for (const auto& [id, f] : s.faces) {
            faces[id] = {{"wire", f.coded ? "coded" : "raw"},
                         {"received", f.received},
                         {"lost", f.lost},
                         {"resyncs", f.resyncs},
                         {"skipped", f.skipped}};
        }
        j["faces"] = faces;
    }
    j["render_ms_median"] = s.render_ms_median;
    j["render_ms_p99"] = s.render_ms_p99;
    j["frame_ms_median"] = s.frame_ms_median;
    j["render_fps"] = s.render_fps;
    j["wall_s"] = s.wall_s;
    j["fps"] = s.fps;
    if (s.camera_focal_px > 0) {
        j["camera_focal_px"] = s.camera_focal_px;
    }
    const char* lp = std::getenv("LP_NUM_THREADS");
    j["lp_num_threads"] = lp != nullptr ? nlohmann::ordered_json(lp) : nlohmann::ordered_json();
    return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace

namespace detail {

double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Scene::Scene(const PlayerOptions& o) : head(scene_head(o, clone)), deformer(head) {
    draw_lists = make_draw_lists(
            head, deformer, clone ? std::optional(clone->binding()) : std::nullopt, !o.full_mesh);
}

std::unique_ptr<Renderer> Scene::make_renderer(const RendererFactory& factory, int w, int h,
                                               int msaa) const {
    auto r = factory(w, h, msaa);
    r->set_mesh(head);
    r->set_draw_indices(draw_lists.moving, draw_lists.still);
    if (clone) {
        r->set_texture(clone->binding());
        Look look = default_look();
        apply_clone_tones(look, *clone);
        r->set_look(look);
    }
    return r;
}

RenderStats summarise(const std::vector<double>& render_ms, const std::vector<double>& frame_ms,
                      double wall_s) {
    RenderStats s;
    s.frames = static_cast<int>(render_ms.size());
    s.wall_s = wall_s;
    const fap::Percentiles render = fap::percentiles_of(render_ms);
    s.render_ms_median = render.median;
    s.render_ms_p99 = render.p99;
    s.frame_ms_median = fap::percentiles_of(frame_ms).median;
    double sum = 0;
    for (double v : render_ms) {
        sum += v;
    }
    s.render_fps = sum > 0 ? 1000.0 * s.frames / sum : 0;
    s.fps = wall_s > 0 ? s.frames / wall_s : 0;
    return s;
}

StatsOutput::StatsOutput(const PlayerOptions& o) : options_(o) {
    if (!o.stats_json.empty()) {
        file_.emplace(o.stats_json);
    }
}

void StatsOutput::finish(const RenderStats& s) {
    if (file_) {
        file_->stream() << format_stats(options_, s);
        file_->finish();
    }
}

void StatsOutput::commit() {
    if (file_) {
        file_->commit();
    }
}

}  // namespace detail

RenderStats run_player(const PlayerOptions& o, const fap::node::Log& log,
                       const RendererFactory& factory) {
    // Every output name is checked before any work; `files` puts the outputs in place at the end.
    fap::RunFiles files = run_files(o);
    files.check();
    fap::media::quiet_library_logs(log.enabled(fap::node::LogLevel::Debug));
    if (!o.export_model.empty()) {
        write_gltf(make_default_head(), o.export_model);
        return {};
    }
    if (o.live) {
        return detail::run_live(o, log, factory, files);
    }
    // Read every input before creating any output, so a bad input leaves nothing behind.
    const fap::FapAnimation anim = fap::read_fap_file(o.fap_file);
    if (anim.frames.empty()) {
        throw fap::InputError("'" + o.fap_file.string() + "' holds no frames");
    }
    const detail::Scene scene(o);
    auto renderer = scene.make_renderer(factory, o.width, o.height, o.msaa);
    const double fps = o.fps.value_or(anim.fps > 0 ? anim.fps : 25.0);
    auto sink = detail::make_frame_sink(o.out, o.width, o.height, fps);
    detail::StatsOutput stats_out(o);

    std::vector<float> positions(scene.head.positions.size());
    std::vector<float> normals(scene.head.positions.size());
    std::vector<double> render_ms, frame_ms;
    render_ms.reserve(anim.frames.size());
    frame_ms.reserve(anim.frames.size());
    cv::Mat bgr;
    Progress progress(std::cerr, o.progress && log.enabled(fap::node::LogLevel::Info),
                      static_cast<int>(anim.frames.size()));
    const auto t_start = detail::Clock::now();
    int done = 0;
    for (const fap::FapFrame& frame : anim.frames) {
        const auto t0 = detail::Clock::now();
        scene.deformer.apply(frame, positions, normals);
        renderer->draw(positions, normals);
        renderer->read_bgr(bgr);
        render_ms.push_back(detail::ms_since(t0));
        sink->write(bgr);
        frame_ms.push_back(detail::ms_since(t0));
        progress.update(++done);
    }
    RenderStats s = detail::summarise(render_ms, frame_ms, detail::ms_since(t_start) / 1000.0);
    s.camera_focal_px = renderer->focal_length_px();
    // Both outputs are complete before either is renamed, so a failure of one leaves neither.
    files.add(sink);
    files.add([&] { stats_out.finish(s); }, [&] { stats_out.commit(); });
    files.commit();
    return s;
}

}  // namespace player
