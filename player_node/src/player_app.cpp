// SPDX-License-Identifier: MIT
// run_player: the offline loop (read .fap, deform, render, write frames) and --export-model.
#include "player/player_app.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <ostream>
#include <vector>

#include "fap/error.hpp"
#include "fap/fap_file.hpp"
#include "frame_sink.hpp"
#include "player/clone_texture.hpp"
#include "player/deformer.hpp"
#include "player/gltf_io.hpp"
#include "player/head_model.hpp"
#include "player/offscreen_renderer.hpp"
#include "player/texture_points.hpp"

namespace player {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double percentile(std::vector<double> v, double q) {
    if (v.empty()) {
        return 0;
    }
    std::sort(v.begin(), v.end());
    const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
    return v[std::min(i, v.size() - 1)];
}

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

FaceMesh load_head(const PlayerOptions& o) {
    return o.model.empty() ? make_default_head() : load_gltf(o.model);
}

void write_stats(const fs::path& path, const PlayerOptions& o, const RenderStats& s) {
    nlohmann::ordered_json j;
    j["fap_file"] = o.fap_file.string();
    j["out"] = o.out.string();
    j["width"] = o.width;
    j["height"] = o.height;
    j["msaa"] = o.msaa;
    j["frames"] = s.frames;
    j["render_ms_median"] = s.render_ms_median;
    j["render_ms_p99"] = s.render_ms_p99;
    j["frame_ms_median"] = s.frame_ms_median;
    j["render_fps"] = s.render_fps;
    j["wall_s"] = s.wall_s;
    j["fps"] = s.fps;
    const char* lp = std::getenv("LP_NUM_THREADS");
    j["lp_num_threads"] = lp != nullptr ? nlohmann::ordered_json(lp) : nlohmann::ordered_json();
    const fs::path tmp = path.string() + ".partial";
    {
        std::ofstream out(tmp, std::ios::trunc);
        out << j.dump(2) << "\n";
        if (!out.flush()) {
            throw fap::InputError("cannot write --stats-json '" + path.string() + "'");
        }
    }
    fs::rename(tmp, path);
}

}  // namespace

RenderStats run_player(const PlayerOptions& o, std::ostream& log) {
    if (!o.export_model.empty()) {
        write_gltf(make_default_head(), o.export_model);
        return {};
    }
    // Read every input before creating any output, so a bad input leaves nothing behind.
    const fap::FapAnimation anim = fap::read_fap_file(o.fap_file);
    if (anim.frames.empty()) {
        throw fap::InputError("'" + o.fap_file.string() + "' holds no frames");
    }
    const FaceMesh head = load_head(o);
    const Deformer deformer(head);
    OffscreenRenderer renderer(o.width, o.height, o.msaa);
    renderer.set_mesh(head);
    std::optional<CloneTexture> clone;
    if (!o.texture.empty()) {
        const cv::Mat photo = cv::imread(o.texture.string(), cv::IMREAD_COLOR);
        if (photo.empty()) {
            throw fap::InputError("--texture '" + o.texture.string() +
                                  "': cannot read it as an image");
        }
        clone = make_clone_texture(head, photo, read_texture_points(o.texture_points));
        renderer.set_texture(clone->binding());
        Look look = default_look();
        apply_skin_tone(look, clone->skin_rgb);
        renderer.set_look(look);
    }
    const double fps = o.fps.value_or(anim.fps > 0 ? anim.fps : 25.0);
    auto sink = detail::make_frame_sink(o.out, o.width, o.height, fps);

    std::vector<float> positions(head.positions.size());
    std::vector<float> normals(head.positions.size());
    std::vector<double> render_ms, frame_ms;
    render_ms.reserve(anim.frames.size());
    frame_ms.reserve(anim.frames.size());
    cv::Mat bgr;
    Progress progress(log, o.progress, static_cast<int>(anim.frames.size()));
    const auto t_start = Clock::now();
    int done = 0;
    for (const fap::FapFrame& frame : anim.frames) {
        const auto t0 = Clock::now();
        deformer.apply(frame, positions, normals);
        renderer.draw(positions, normals);
        renderer.read_bgr(bgr);
        render_ms.push_back(ms_since(t0));
        sink->write(bgr);
        frame_ms.push_back(ms_since(t0));
        progress.update(++done);
    }
    sink->commit();
    RenderStats s;
    s.frames = done;
    s.wall_s = ms_since(t_start) / 1000.0;
    s.render_ms_median = percentile(render_ms, 0.5);
    s.render_ms_p99 = percentile(render_ms, 0.99);
    s.frame_ms_median = percentile(frame_ms, 0.5);
    double sum = 0;
    for (double v : render_ms) {
        sum += v;
    }
    s.render_fps = sum > 0 ? 1000.0 * done / sum : 0;
    s.fps = s.wall_s > 0 ? done / s.wall_s : 0;
    if (!o.stats_json.empty()) {
        write_stats(o.stats_json, o, s);
    }
    return s;
}

}  // namespace player
