// SPDX-License-Identifier: MIT
// run_player: the offline loop (read .fap, deform, render, write frames), --export-model, and what
// the offline and the live loop (run_live.cpp) share: the scene, the stats and their JSON.
#include "player/player_app.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdint>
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
#include "fap/fap_frame.hpp"
#include "fap/media/video_check.hpp"
#include "fap/program/stop_signals.hpp"
#include "fap/run_files.hpp"
#include "fap/stderr_capture.hpp"
#include "fap/texture_points.hpp"
#include "frame_sink.hpp"
#include "player/clone.hpp"
#include "player/deformer.hpp"
#include "player/gltf_io.hpp"
#include "player/head_model.hpp"
#include "player/renderer.hpp"
#include "scene.hpp"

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
        open_line_ = done != total_;
    }
    /// Ends a bar cut short, so the next message starts on a line of its own.
    void finish() {
        if (open_line_) {
            log_ << '\n' << std::flush;
            open_line_ = false;
        }
    }

private:
    std::ostream& log_;
    bool on_;
    int total_;
    bool open_line_ = false;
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
    cv::Mat photo;
    {
        // libpng warns on its own about colour profiles OpenCV ignores anyway (an sRGB profile
        // it calls incorrect): not the user's business, and never before an error line.
        const fap::StderrCapture png_warnings;
        photo = cv::imread(o.texture.string(), cv::IMREAD_COLOR);
    }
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
        // No latency measured is null, not 0 ms (a run that received nothing, say).
        const auto ms = [&](double v) {
            return s.latency_ms.count > 0 ? nlohmann::ordered_json(v) : nlohmann::ordered_json();
        };
        j["latency_ms"] = {{"median", ms(s.latency_ms.median)},
                           {"p99", ms(s.latency_ms.p99)},
                           {"max", ms(s.latency_ms.max)},
                           {"count", s.latency_ms.count}};
        j["nothing_arrived"] = s.nothing_arrived;
        nlohmann::ordered_json faces = nlohmann::ordered_json::object();
        for (const auto& [id, f] : s.faces) {
            faces[id] = {{"wire", f.coded ? "coded" : "raw"},
                         {"received", f.received},
                         {"lost", f.lost},
                         {"resyncs", f.resyncs},
                         {"skipped", f.skipped}};
        }
        j["faces"] = faces;
        if (s.serve) {
            const ServeCounts& v = *s.serve;
            const auto pct = [](const fap::Percentiles& p) {
                const auto at = [&](double x) {
                    return p.count > 0 ? nlohmann::ordered_json(x) : nlohmann::ordered_json();
                };
                return nlohmann::ordered_json{{"median", at(p.median)},
                                              {"p99", at(p.p99)},
                                              {"max", at(p.max)},
                                              {"count", p.count}};
            };
            j["serve"] = {{"url", v.url},
                          {"viewers_total", v.viewers_total},
                          {"viewers_refused", v.viewers_refused},
                          {"viewers_peak", v.viewers_peak},
                          {"parts_published", v.parts_published},
                          {"pictures_encoded", v.pictures_encoded},
                          {"parts_served", v.parts_served},
                          {"parts_skipped", v.parts_skipped},
                          {"served_latency_ms", pct(v.served_latency_ms)},
                          {"encode_ms", pct(v.encode_ms)}};
        }
    }
    if (!o.live) {
        j["frames_clamped"] = s.samples_clamped;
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

RenderStats run_player(const PlayerOptions& o, const fap::program::Log& log,
                       const RendererFactory& factory) {
    // Every output name is checked before any work; `files` puts the outputs in place at the end.
    fap::RunFiles files = run_files(o);
    files.check();
    fap::media::quiet_library_logs(log.enabled(fap::program::LogLevel::Debug));
    if (!o.export_model.empty()) {
        write_gltf(make_default_head(), o.export_model);
        return {};
    }
    if (o.live) {
        return detail::run_live(o, log, factory, files);
    }
    // A render stopped half way is no video: a stop request ends the loop with
    // fap::program::Stopped, and unwinding removes the partial outputs.
    const fap::program::StopOnSignals stop_on_signals;
    // Read every input before creating any output, so a bad input leaves nothing behind.
    fap::FapAnimation anim = fap::read_fap_file(o.fap_file);
    if (anim.frames.empty()) {
        throw fap::InputError("'" + o.fap_file.string() + "' holds no frames");
    }
    // Values beyond the FAP table would tear the mesh: clamped, as the live player does, and
    // counted (frames_clamped).
    std::uint64_t clamped = 0;
    for (std::size_t i = 0; i < anim.frames.size(); ++i) {
        if (fap::clamp_to_table(anim.frames[i]) > 0 && clamped++ == 0) {
            FAP_LOG(log, Warn,
                    "'" << o.fap_file.string() << "': frame " << i
                        << " (and maybe more) holds values beyond the FAP table's range; "
                           "clamping them (counted in frames_clamped)");
        }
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
    Progress progress(std::cerr, o.progress && log.enabled(fap::program::LogLevel::Info),
                      static_cast<int>(anim.frames.size()));
    const auto t_start = detail::Clock::now();
    int done = 0;
    for (const fap::FapFrame& frame : anim.frames) {
        if (fap::program::stop_requested()) {
            progress.finish();
            throw fap::program::Stopped(fap::program::stop_signal(),
                                        "after " + std::to_string(done) + " of " +
                                                std::to_string(anim.frames.size()) +
                                                " frames: nothing written");
        }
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
    s.samples_clamped = clamped;
    // Both outputs are complete before either is renamed, so a failure of one leaves neither.
    files.add(sink);
    files.add([&] { stats_out.finish(s); }, [&] { stats_out.commit(); });
    files.commit();
    return s;
}

}  // namespace player
