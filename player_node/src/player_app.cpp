// SPDX-License-Identifier: MIT
// run_player: the offline loop (read .fap, deform, render, write frames) and --export-model.
#include "player/player_app.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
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
#include "fap/node/stop_signals.hpp"
#include "fap/texture_points.hpp"
#include "fap/transport/fap_stream.hpp"
#include "fap/transport/participant.hpp"
#include "fap/transport/security.hpp"
#include "frame_sink.hpp"
#include "player/clone_texture.hpp"
#include "player/deformer.hpp"
#include "player/gltf_io.hpp"
#include "player/head_model.hpp"
#include "player/renderer.hpp"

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

/// The head, its deformer and the optional clone texture: everything a renderer is set up from.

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
struct Scene {
    FaceMesh head;
    Deformer deformer;
    std::optional<CloneTexture> clone;

    explicit Scene(const PlayerOptions& o)
        : head(o.model.empty() ? make_default_head() : load_gltf(o.model)), deformer(head) {
        if (!o.texture.empty()) {
            require_texture_size(o.texture);
            const cv::Mat photo = cv::imread(o.texture.string(), cv::IMREAD_COLOR);
            if (photo.empty()) {
                throw fap::InputError("--texture '" + o.texture.string() +
                                      "': cannot read it as an image");
            }
            clone = make_clone_texture(head, photo, fap::read_texture_points(o.texture_points));
        }
    }

    [[nodiscard]] std::unique_ptr<Renderer> make_renderer(const RendererFactory& factory, int w,
                                                          int h, int msaa) const {
        auto r = factory(w, h, msaa);
        r->set_mesh(head);
        if (clone) {
            r->set_texture(clone->binding());
            Look look = default_look();
            apply_skin_tone(look, clone->skin_rgb);
            r->set_look(look);
        }
        return r;
    }
};

/// Per-frame timings -> RenderStats.
RenderStats summarise(const std::vector<double>& render_ms, const std::vector<double>& frame_ms,
                      double wall_s) {
    RenderStats s;
    s.frames = static_cast<int>(render_ms.size());
    s.wall_s = wall_s;
    s.render_ms_median = percentile(render_ms, 0.5);
    s.render_ms_p99 = percentile(render_ms, 0.99);
    s.frame_ms_median = percentile(frame_ms, 0.5);
    double sum = 0;
    for (double v : render_ms) {
        sum += v;
    }
    s.render_fps = sum > 0 ? 1000.0 * s.frames / sum : 0;
    s.fps = wall_s > 0 ? s.frames / wall_s : 0;
    return s;
}

RenderStats run_live(const PlayerOptions& o, const fap::node::Log& log,
                     const RendererFactory& factory);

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
    }
    j["render_ms_median"] = s.render_ms_median;
    j["render_ms_p99"] = s.render_ms_p99;
    j["frame_ms_median"] = s.frame_ms_median;
    j["render_fps"] = s.render_fps;
    j["wall_s"] = s.wall_s;
    j["fps"] = s.fps;
    const char* lp = std::getenv("LP_NUM_THREADS");
    j["lp_num_threads"] = lp != nullptr ? nlohmann::ordered_json(lp) : nlohmann::ordered_json();
    return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

// --stats-json, claimed when the run starts (a bad name fails before any frame is drawn) and
// put in place together with the frames: both are complete before either is renamed, so a
// failure of one leaves neither.
class StatsOutput {
public:
    explicit StatsOutput(const PlayerOptions& o) : options_(o) {
        if (!o.stats_json.empty()) {
            file_.emplace(o.stats_json);
        }
    }
    void commit_with(detail::FrameSink& sink, const RenderStats& s) {
        if (file_) {
            file_->stream() << format_stats(options_, s);
            file_->finish();
        }
        sink.commit();
        if (file_) {
            file_->commit();
        }
    }

private:
    const PlayerOptions& options_;
    std::optional<fap::AtomicFile> file_;
};

}  // namespace

RenderStats run_player(const PlayerOptions& o, const fap::node::Log& log,
                       const RendererFactory& factory) {
    fap::media::quiet_library_logs(log.enabled(fap::node::LogLevel::Debug));
    if (!o.export_model.empty()) {
        write_gltf(make_default_head(), o.export_model);
        return {};
    }
    if (o.live) {
        return run_live(o, log, factory);
    }
    // Read every input before creating any output, so a bad input leaves nothing behind.
    const fap::FapAnimation anim = fap::read_fap_file(o.fap_file);
    if (anim.frames.empty()) {
        throw fap::InputError("'" + o.fap_file.string() + "' holds no frames");
    }
    const Scene scene(o);
    auto renderer = scene.make_renderer(factory, o.width, o.height, o.msaa);
    const double fps = o.fps.value_or(anim.fps > 0 ? anim.fps : 25.0);
    auto sink = detail::make_frame_sink(o.out, o.width, o.height, fps);
    StatsOutput stats_out(o);

    std::vector<float> positions(scene.head.positions.size());
    std::vector<float> normals(scene.head.positions.size());
    std::vector<double> render_ms, frame_ms;
    render_ms.reserve(anim.frames.size());
    frame_ms.reserve(anim.frames.size());
    cv::Mat bgr;
    Progress progress(std::cerr, o.progress && log.enabled(fap::node::LogLevel::Info),
                      static_cast<int>(anim.frames.size()));
    const auto t_start = Clock::now();
    int done = 0;
    for (const fap::FapFrame& frame : anim.frames) {
        const auto t0 = Clock::now();
        scene.deformer.apply(frame, positions, normals);
        renderer->draw(positions, normals);
        renderer->read_bgr(bgr);
        render_ms.push_back(ms_since(t0));
        sink->write(bgr);
        frame_ms.push_back(ms_since(t0));
        progress.update(++done);
    }
    const RenderStats s = summarise(render_ms, frame_ms, ms_since(t_start) / 1000.0);
    stats_out.commit_with(*sink, s);
    return s;
}

namespace {

/// One face seen on the stream: its latest frame, and whether its writer went away.
struct LiveFace {
    fap::FapFrame frame;
    bool gone = false;
};

/// cols x rows of the smallest near-square grid holding n tiles.
std::pair<int, int> grid_for(std::size_t n) {
    int cols = 1;
    while (static_cast<std::size_t>(cols * cols) < n) {
        ++cols;
    }
    const int rows = static_cast<int>((n + static_cast<std::size_t>(cols) - 1) /
                                      static_cast<std::size_t>(cols));
    return {cols, std::max(rows, 1)};
}

// Warns once per face that has two publishers at once; returns how many faces were new.
std::uint64_t warn_of_faces_with_several_writers(fap::transport::FapReader& reader,
                                                 const fap::node::Log& log) {
    const auto faces = reader.faces_with_several_writers();
    for (const auto& id : faces) {
        FAP_NODE_LOG(log, Warn,
                     "face '" << id
                              << "' has two or more publishers at once: their frames are merged "
                                 "into one face (each tracker needs its own --face-id)");
    }
    return faces.size();
}

const char* config_name(fap::transport::ConfigSource c) {
    switch (c) {
        case fap::transport::ConfigSource::BuiltinLoopback:
            return "built-in loopback-only config";
        case fap::transport::ConfigSource::ConfigFile:
            return "--dds-config";
        case fap::transport::ConfigSource::Environment:
            return "CYCLONEDDS_URI";
    }
    return "?";
}

RenderStats run_live(const PlayerOptions& o, const fap::node::Log& log,
                     const RendererFactory& factory) {
    const Scene scene(o);
    fap::transport::Participant participant(
            static_cast<std::uint32_t>(o.domain),
            o.dds_config.empty() ? std::nullopt : std::optional(o.dds_config),
            o.secure_dir.empty() ? std::nullopt : std::optional(o.secure_dir));
    fap::transport::ReaderOptions ro;
    ro.delivery =
            o.reliable ? fap::transport::Delivery::Reliable : fap::transport::Delivery::BestEffort;
    if (!o.face_id.empty()) {
        ro.face_id = o.face_id;
    }
    fap::transport::FapReader reader(participant, ro);
    const double fps = o.fps.value_or(25.0);
    auto sink = detail::make_frame_sink(o.out, o.width, o.height, fps);
    StatsOutput stats_out(o);
    FAP_NODE_LOG(log, Info,
                 "live on DDS domain "
                         << o.domain << " (" << config_name(participant.config_source())
                         << (participant.secure()
                                     ? ", DDS Security on: --secure '" + o.secure_dir.string() + "'"
                                     : std::string(", DDS Security off"))
                         << "), "
                         << (o.face_id.empty() ? std::string("all faces")
                                               : "face '" + o.face_id + "'")
                         << ", " << fps << " frames/s -> " << o.out.string());

    const fap::node::StopOnSignals stop_on_signals;

    std::map<std::string, LiveFace> faces;  // ordered: a face keeps its tile
    if (!o.face_id.empty()) {
        faces[o.face_id] = LiveFace{};  // neutral until the first frame
    }
    std::unique_ptr<Renderer> renderer;
    std::pair<int, int> grid{0, 0};
    std::vector<float> positions(scene.head.positions.size());
    std::vector<float> normals(scene.head.positions.size());
    cv::Mat canvas(o.height, o.width, CV_8UC3), tile;
    std::vector<double> render_ms, frame_ms;
    const auto bg = default_look().background;
    const cv::Scalar background(255.0 * bg[2], 255.0 * bg[1], 255.0 * bg[0]);
    const auto period = std::chrono::duration<double>(1.0 / fps);
    const auto t_start = Clock::now();
    auto next_tick = t_start;
    int written = 0;
    int repeated = 0;
    std::uint64_t received = 0;
    std::uint64_t clamped = 0;
    std::uint64_t several_writers = 0;
    while (!fap::node::stop_requested()) {
        const auto now = Clock::now();
        if (now < next_tick) {
            const auto wait =
                    std::chrono::duration_cast<std::chrono::milliseconds>(next_tick - now);
            (void)reader.wait_for(std::max(wait, std::chrono::milliseconds(1)));
        }
        for (auto& sample : reader.take()) {
            ++received;
            // Values beyond the FAP table would tear the mesh: clamp them, and count it.
            if (fap::clamp_to_table(sample.frame) > 0) {
                if (clamped++ == 0) {
                    FAP_NODE_LOG(log, Warn,
                                 "face '" << sample.face_id
                                          << "' sent values beyond the FAP table's range; "
                                             "clamping them (counted in samples_clamped)");
                }
            }
            LiveFace& f = faces[sample.face_id];
            if (f.gone || (f.frame.count() == 0 && sample.frame.count() > 0)) {
                FAP_NODE_LOG(log, Info, "face '" << sample.face_id << "' is live");
            }
            f.frame = sample.frame;
            f.gone = false;
        }
        several_writers += warn_of_faces_with_several_writers(reader, log);
        for (const auto& id : reader.faces_gone()) {
            if (auto it = faces.find(id); it != faces.end() && !it->second.gone) {
                it->second.gone = true;
                if (o.neutral_when_gone) {
                    it->second.frame = fap::FapFrame{};
                }
                FAP_NODE_LOG(log, Info,
                             "face '" << id << "' went away ("
                                      << (o.neutral_when_gone ? "neutral" : "holding its last pose")
                                      << ")");
            }
        }
        if (Clock::now() < next_tick) {
            continue;
        }
        next_tick += std::chrono::duration_cast<Clock::duration>(period);
        const auto t0 = Clock::now();
        const auto want = grid_for(std::max<std::size_t>(faces.size(), 1));
        if (want != grid || !renderer) {
            grid = want;
            renderer = scene.make_renderer(factory, std::max(16, o.width / grid.first),
                                           std::max(16, o.height / grid.second), o.msaa);
        }
        canvas.setTo(background);
        int k = 0;
        for (const auto& [id, face] : faces) {
            scene.deformer.apply(face.frame, positions, normals);
            renderer->draw(positions, normals);
            renderer->read_bgr(tile);
            const cv::Rect at((k % grid.first) * renderer->width(),
                              (k / grid.first) * renderer->height(), renderer->width(),
                              renderer->height());
            tile.copyTo(canvas(at & cv::Rect(0, 0, o.width, o.height)));
            ++k;
        }
        render_ms.push_back(ms_since(t0));
        sink->write(canvas);
        frame_ms.push_back(ms_since(t0));
        ++written;
        // Keep the video on the wall clock: ticks that passed while this frame was rendered
        // repeat it, so a slow player's video lasts as long as the stream and stays in sync.
        // At most a second of ticks is filled at once; an output slower than real time drops
        // the rest instead of falling ever further behind.
        const double behind = std::chrono::duration<double>(Clock::now() - next_tick) / period;
        if (behind >= 1.0) {
            const auto missed = static_cast<long>(behind);
            long fill = std::min(missed, static_cast<long>(std::ceil(fps)));
            if (o.duration_s > 0) {  // never more ticks than the run lasts
                fill = std::min(fill, static_cast<long>(o.duration_s * fps) + 1 - written);
            }
            for (long i = 0; i < fill && (o.max_frames == 0 || written < o.max_frames); ++i) {
                sink->repeat_last(canvas);
                ++written;
                ++repeated;
            }
            next_tick += std::chrono::duration_cast<Clock::duration>(period *
                                                                     static_cast<double>(missed));
        }
        const double elapsed = ms_since(t_start) / 1000.0;
        if ((o.max_frames > 0 && written >= o.max_frames) ||
            (o.duration_s > 0 && elapsed >= o.duration_s)) {
            break;
        }
    }
    if (participant.secure()) {
        const auto rejected = fap::transport::security_rejections();
        FAP_NODE_LOG(log, Info,
                     "DDS Security refused " << rejected.participants << " remote participant(s) ("
                                             << rejected.events << " log lines)");
    }
    RenderStats s = summarise(render_ms, frame_ms, ms_since(t_start) / 1000.0);
    s.frames = written;
    s.frames_repeated = repeated;
    s.samples_received = received;
    s.samples_malformed = reader.malformed_samples();
    s.samples_clamped = clamped;
    s.faces_with_several_writers = several_writers;
    s.fps = s.wall_s > 0 ? s.frames / s.wall_s : 0;
    stats_out.commit_with(*sink, s);
    return s;
}

}  // namespace

}  // namespace player
