// SPDX-License-Identifier: MIT
// run_live: frames from DDS -> deform -> render -> images on the wall clock (or, with --no-render,
// decode only), --record-fap, --serve, and the latency from each frame's source time to its pixels.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/fap_file.hpp"
#include "fap/latency.hpp"
#include "fap/program/stop_signals.hpp"
#include "fap/transport/security.hpp"
#include "frame_sink.hpp"
#include "live_receiver.hpp"
#include "player/live_server.hpp"
#include "player/look.hpp"
#include "scene.hpp"

namespace player::detail {
namespace {

/// One face seen on the stream: its latest frame, whether that frame still has to reach an
/// image (its latency is measured then), and whether its writer went away.
struct LiveFace {
    fap::FapFrame frame;
    bool unseen = false;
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

/// --record-fap: the frames of one face as they arrived, through a crash-safe fap::FapRecorder.
/// The recording's frame rate is the one its face description announces, so frames that come
/// before the description wait for it (at most kWaitForDescription).
class FaceRecording {
public:
    FaceRecording(const PlayerOptions& o, const fap::program::Log& log)
        : target_(o.record_fap), face_(o.face_id), fallback_fps_(o.fps.value_or(25.0)), log_(log) {
        // Checked now, so a bad name fails before the run rather than at its end.
        fap::check_output(target_, fap::OutputKind::Stream);
    }

    void add(const ArrivedFrame& f, const LiveReceiver& receiver) {
        if (face_.empty()) {
            face_ = f.face_id;
            FAP_LOG(log_, Info, "recording face '" << face_ << "' to '" << target_.string() << "'");
        }
        if (f.face_id != face_) {
            if (!warned_other_) {
                warned_other_ = true;
                FAP_LOG(log_, Warn,
                        "--record-fap records one face ('"
                                << face_ << "'); face '" << f.face_id
                                << "' is not recorded (give --face-id to choose)");
            }
            return;
        }
        if (!recorder_) {
            if (waiting_.empty()) {
                first_waiting_ = Clock::now();
            }
            waiting_.push_back(f.frame);
            open_when_described(receiver, false);
            return;
        }
        recorder_->append(f.frame);
    }

    /// Writes the recording to its temporary (commit() renames it). With no frame of its face
    /// there is nothing to write: a .fap of no frames is not a recording (player_node refuses
    /// one), so none is made and whatever is under the name stays.
    void finish(const LiveReceiver& receiver) {
        if (!recorder_ && waiting_.empty()) {
            FAP_LOG(log_, Warn,
                    "--record-fap '" << target_.string()
                                     << "': no frame to record, no file written");
            return;
        }
        open_when_described(receiver, true);
        recorder_->finish();
    }
    void commit() {
        if (recorder_) {
            recorder_->commit();
        }
    }

private:
    static constexpr std::chrono::seconds kWaitForDescription{1};

    void open_when_described(const LiveReceiver& receiver, bool now) {
        if (recorder_) {
            return;
        }
        std::optional<double> fps = receiver.described_fps(face_);
        if (!fps && !now && Clock::now() - first_waiting_ < kWaitForDescription) {
            return;
        }
        if (!fps && !waiting_.empty()) {
            FAP_LOG(log_, Warn,
                    "no description of face '" << face_ << "' arrived: recording at "
                                               << fallback_fps_ << " frames/s");
        }
        recorder_.emplace(target_, face_.empty() ? "fapcast" : face_, fps.value_or(fallback_fps_));
        for (const auto& frame : waiting_) {
            recorder_->append(frame);
        }
        waiting_.clear();
    }

    std::filesystem::path target_;
    std::string face_;
    double fallback_fps_;
    const fap::program::Log& log_;
    std::optional<fap::FapRecorder> recorder_;
    std::vector<fap::FapFrame> waiting_;
    Clock::time_point first_waiting_;
    bool warned_other_ = false;
};

/// The faces on the stream, updated from what the receiver delivers.
class LiveFaces {
public:
    LiveFaces(const PlayerOptions& o, const fap::program::Log& log) : options_(o), log_(log) {
        if (!o.face_id.empty()) {
            faces_[o.face_id] = LiveFace{};  // neutral until the first frame
        }
    }

    /// Takes one arrival: the face's new pose.
    void arrive(ArrivedFrame& f) {
        // Values beyond the FAP table would tear the mesh: clamp them, and count it.
        if (fap::clamp_to_table(f.frame) > 0 && clamped_++ == 0) {
            FAP_LOG(log_, Warn,
                    "face '" << f.face_id
                             << "' sent values beyond the FAP table's range; clamping them "
                                "(counted in samples_clamped)");
        }
        LiveFace& face = faces_[f.face_id];
        if (face.gone || (face.frame.count() == 0 && f.frame.count() > 0)) {
            FAP_LOG(log_, Info, "face '" << f.face_id << "' is live");
        }
        face.frame = std::move(f.frame);
        face.unseen = true;
        face.gone = false;
    }

    /// Marks faces whose writer left; true when that changes what is drawn (--on-gone neutral).
    bool leave(const std::vector<std::string>& gone) {
        bool changed = false;
        for (const auto& id : gone) {
            if (auto it = faces_.find(id); it != faces_.end() && !it->second.gone) {
                it->second.gone = true;
                if (options_.neutral_when_gone) {
                    it->second.frame = fap::FapFrame{};
                    it->second.unseen = false;
                    changed = true;
                }
                FAP_LOG(log_, Info,
                        "face '" << id << "' went away ("
                                 << (options_.neutral_when_gone ? "neutral"
                                                                : "holding its last pose")
                                 << ")");
            }
        }
        return changed;
    }

    /// The latency of every face frame not yet shown, now that it is. A frame replaced by a newer
    /// one of its face before it was drawn never reached a pixel: it is not counted.
    void shown(std::vector<double>& latency_ms) {
        for (auto& [id, face] : faces_) {
            if (std::exchange(face.unseen, false)) {
                if (const auto ms = fap::ms_since_source(face.frame.timestamp_ns)) {
                    latency_ms.push_back(*ms);
                }
            }
        }
    }

    /// The newest source time among the face frames not yet shown (what a picture drawn now
    /// shows first); nullopt when none, or when they carry a media time.
    [[nodiscard]] std::optional<std::int64_t> newest_unseen_source() const {
        std::optional<std::int64_t> newest;
        for (const auto& [id, face] : faces_) {
            if (face.unseen && fap::ms_since_source(face.frame.timestamp_ns) &&
                (!newest || face.frame.timestamp_ns > *newest)) {
                newest = face.frame.timestamp_ns;
            }
        }
        return newest;
    }

    [[nodiscard]] const std::map<std::string, LiveFace>& all() const { return faces_; }
    [[nodiscard]] std::uint64_t clamped() const { return clamped_; }

private:
    const PlayerOptions& options_;
    const fap::program::Log& log_;
    std::map<std::string, LiveFace> faces_;  // ordered: a face keeps its tile
    std::uint64_t clamped_ = 0;
};

/// Deforms and draws every face into its tile of one canvas.
class GridPainter {
public:
    GridPainter(const PlayerOptions& o, const RendererFactory& factory)
        : options_(o), factory_(factory), scene_(o), canvas_(o.height, o.width, CV_8UC3) {
        positions_.resize(scene_.head.positions.size());
        normals_.resize(scene_.head.positions.size());
        const auto bg = default_look().background;
        background_ = cv::Scalar(255.0 * bg[2], 255.0 * bg[1], 255.0 * bg[0]);
    }

    const cv::Mat& paint(const std::map<std::string, LiveFace>& faces) {
        const auto want = grid_for(std::max<std::size_t>(faces.size(), 1));
        if (want != grid_ || !renderer_) {
            grid_ = want;
            renderer_ = scene_.make_renderer(factory_, std::max(16, options_.width / grid_.first),
                                             std::max(16, options_.height / grid_.second),
                                             options_.msaa);
        }
        canvas_.setTo(background_);
        int k = 0;
        for (const auto& [id, face] : faces) {
            scene_.deformer.apply(face.frame, positions_, normals_);
            renderer_->draw(positions_, normals_);
            renderer_->read_bgr(tile_);
            const cv::Rect at((k % grid_.first) * renderer_->width(),
                              (k / grid_.first) * renderer_->height(), renderer_->width(),
                              renderer_->height());
            tile_.copyTo(canvas_(at & cv::Rect(0, 0, options_.width, options_.height)));
            ++k;
        }
        return canvas_;
    }
    [[nodiscard]] const cv::Mat& canvas() const { return canvas_; }

    /// Where paint() put each face (--serve's page shows each one alone).
    [[nodiscard]] std::vector<FaceTile> tiles(
            const std::map<std::string, LiveFace>& faces,
            const std::map<std::string, FaceStreamCounts>& counts) const {
        std::vector<FaceTile> out;
        if (!renderer_) {
            return out;
        }
        int k = 0;
        for (const auto& [id, face] : faces) {
            const cv::Rect at = cv::Rect((k % grid_.first) * renderer_->width(),
                                         (k / grid_.first) * renderer_->height(),
                                         renderer_->width(), renderer_->height()) &
                                cv::Rect(0, 0, options_.width, options_.height);
            FaceTile t{id, at.x, at.y, at.width, at.height, 0, 0, face.gone};
            if (const auto c = counts.find(id); c != counts.end()) {
                t.received = c->second.received;
                t.lost = c->second.lost;
            }
            out.push_back(std::move(t));
            ++k;
        }
        return out;
    }

    /// Makes the renderer of a one-face grid and draws the neutral head with it once: llvmpipe
    /// compiles each shader variant at its first draw (0.2-0.6 s for a clone when Mesa's shader
    /// cache is cold), which is better spent before subscribing than on the sender's first frames.
    void warm_up() {
        (void)paint({});
        scene_.deformer.apply(fap::FapFrame{}, positions_, normals_);
        renderer_->draw(positions_, normals_);
    }

private:
    const PlayerOptions& options_;
    const RendererFactory& factory_;
    Scene scene_;
    std::unique_ptr<Renderer> renderer_;
    std::pair<int, int> grid_{0, 0};
    std::vector<float> positions_;
    std::vector<float> normals_;
    cv::Mat canvas_;
    cv::Mat tile_;
    cv::Scalar background_;
};

/// --frame-log: a CSV row per video frame (or, with --no-render, per decoded frame), so that a
/// video can be lined up with its source (side_by_side --frames-shown) and latency followed over
/// time. Written through a fap::AtomicFile: complete under its name or not at all.
class FrameLog {
public:
    explicit FrameLog(const std::filesystem::path& target) : file_(target) {
        file_.stream() << "frame,t_s,source_frame,latency_ms\n";
    }
    /// `source_frame` -1: no face frame yet; `latency_ms` nullopt: nothing new (a repeat).
    void add(long long frame, double t_s, long long source_frame,
             std::optional<double> latency_ms) {
        auto& out = file_.stream();
        out << frame << ',' << t_s << ',' << source_frame << ',';
        if (latency_ms) {
            out << *latency_ms;
        }
        // Row by row to the file, so a player killed (kill -9) leaves every row in its partial.
        out << '\n' << std::flush;
    }
    void finish() { file_.finish(); }
    void commit() { file_.commit(); }

private:
    fap::AtomicFile file_;
};

/// The frame number the first face shows (the one a single-face player shows), -1 before any.
long long first_face_frame(const std::map<std::string, LiveFace>& faces) {
    if (faces.empty()) {
        return -1;
    }
    const fap::FapFrame& frame = faces.begin()->second.frame;
    // Widened before the conditional: with the 32-bit frame number the -1 became 4294967295.
    return frame.count() > 0 || frame.frame_number > 0 ? static_cast<long long>(frame.frame_number)
                                                       : -1LL;
}

}  // namespace

RenderStats run_live(const PlayerOptions& o, const fap::program::Log& log,
                     const RendererFactory& factory, fap::RunFiles& files) {
    // From the start: a signal while the renderer and DDS start up is a stop request too (the run
    // ends where the loop begins), not a kill that leaves the partial outputs behind.
    const fap::program::StopOnSignals stop_on_signals;
    // Inputs and outputs first (a bad name fails before any frame), then DDS.
    LiveFaces faces(o, log);
    std::optional<GridPainter> painter;
    std::unique_ptr<FrameSink> sink;
    const double fps = o.fps.value_or(25.0);
    // The port first: one in use is an error before the renderer or DDS start.
    std::optional<LiveServer> server;
    if (o.serve_port >= 0) {
        LiveServerOptions so;
        so.address = ServeAddress{o.serve_host, o.serve_port};
        so.max_viewers = o.max_viewers;
        so.width = o.width;
        so.height = o.height;
        so.fps = fps;
        server.emplace(so);
    }
    if (!o.no_render) {
        painter.emplace(o, factory);
        painter->warm_up();  // the renderer's start-up (0.2-0.8 s) before any frame
        if (!o.out.empty()) {
            sink = make_frame_sink(o.out, o.width, o.height, fps);
        }
    }
    StatsOutput stats_out(o);
    std::optional<FaceRecording> recording;
    if (!o.record_fap.empty()) {
        recording.emplace(o, log);
    }
    std::optional<FrameLog> frame_log;
    if (!o.frame_log.empty()) {
        frame_log.emplace(o.frame_log);
    }
    LiveReceiver receiver(o, log);
    const std::string to = o.out == "-"    ? std::string("standard output (y4m)")
                           : o.out.empty() ? std::string("HTTP only")
                                           : o.out.string();
    FAP_LOG(log, Info,
            "live on " << receiver.describe() << ", "
                       << (o.no_render ? std::string("decode only (--no-render)")
                                       : std::to_string(fps) + " frames/s -> " + to));
    if (server) {
        FAP_LOG(log, Info,
                "serving on " << server->url() << " (the page; " << server->url() << "stream.mjpg, "
                              << server->url() << "stats.json; at most " << o.max_viewers
                              << " viewers)");
    }
    // The server's /stats.json: the faces' tiles and counts, refreshed every tick.
    const auto tell_server = [&](int frames) {
        if (!server) {
            return;
        }
        PlayerStatus st;
        st.faces = painter->tiles(faces.all(), receiver.faces());
        st.frames = static_cast<std::uint64_t>(frames);
        st.frames_decoded = receiver.frames_decoded();
        for (const auto& [id, f] : receiver.faces()) {
            st.frames_lost += f.lost;
        }
        server->set_status(std::move(st));
    };
    const auto write_frame = [&](const cv::Mat& canvas) {
        if (sink) {
            sink->write(canvas);
        }
    };
    const auto repeat_frame = [&] {
        if (sink) {
            sink->repeat_last(painter->canvas());
        }
        if (server) {
            server->repeat();
        }
    };

    std::vector<double> render_ms, frame_ms, latency_ms;
    // The video holds one frame per slot of 1/fps since the start, so it stays on the wall clock.
    // A new pose goes out at once, for the lowest latency, as long as the video is at most one
    // frame ahead of its slots; a slot that ends with no new pose repeats the last image.
    const auto period = std::chrono::duration<double>(1.0 / fps);
    const auto t_start = Clock::now();
    std::int64_t slots_dropped = 0;  // slots an output slower than real time gave up on
    const auto slots_started = [&](Clock::time_point t) {
        return static_cast<std::int64_t>(std::floor((t - t_start) / period)) + 1 - slots_dropped;
    };
    int written = 0;
    int repeated = 0;
    std::uint64_t several_writers = 0;
    std::uint64_t logged = 0;  // --no-render: decoded frames logged
    const auto seconds_since_start = [&] { return ms_since(t_start) / 1000.0; };
    // The video frame about to be written (`written` is its index).
    const auto log_frame = [&](std::optional<double> latency) {
        if (frame_log) {
            frame_log->add(written, seconds_since_start(), first_face_frame(faces.all()), latency);
        }
    };
    bool dirty = true;  // the picture would differ from the last one written (or there is none)
    const auto finished = [&] {
        const double elapsed = ms_since(t_start) / 1000.0;
        const int done = o.no_render ? static_cast<int>(receiver.frames_decoded()) : written;
        return (o.max_frames > 0 && done >= o.max_frames) ||
               (o.duration_s > 0 && elapsed >= o.duration_s);
    };
    while (!fap::program::stop_requested() && !finished() && !(sink && sink->closed())) {
        for (auto& f : receiver.take()) {
            if (recording) {
                recording->add(f, receiver);
            }
            if (o.no_render) {  // as far as a frame goes here: decoded (and recorded)
                const auto ms = fap::ms_since_source(f.frame.timestamp_ns);
                if (ms) {
                    latency_ms.push_back(*ms);
                }
                if (frame_log) {
                    frame_log->add(static_cast<long long>(++logged) - 1, seconds_since_start(),
                                   f.frame.frame_number, ms);
                }
            }
            faces.arrive(f);
            dirty = true;
        }
        dirty = faces.leave(receiver.faces_gone()) || dirty;
        for (const auto& id : receiver.faces_with_several_writers()) {
            FAP_LOG(log, Warn,
                    "face '" << id
                             << "' has two or more publishers at once: their frames are "
                                "merged into one face (each tracker needs its own --face-id)");
            ++several_writers;
        }
        if (o.no_render) {
            receiver.wait(std::chrono::milliseconds(100));
            continue;
        }
        const std::int64_t started = slots_started(Clock::now());
        if (written >= started && !(dirty && written <= started)) {
            const auto next_slot =
                    t_start + std::chrono::duration_cast<Clock::duration>(
                                      period * static_cast<double>(started + slots_dropped));
            receiver.wait(
                    std::max(std::chrono::ceil<std::chrono::milliseconds>(next_slot - Clock::now()),
                             std::chrono::milliseconds(1)));
            continue;
        }
        const auto t0 = Clock::now();
        if (dirty) {
            const cv::Mat& canvas = painter->paint(faces.all());
            render_ms.push_back(ms_since(t0));
            if (server) {  // first: a viewer should not wait for the video encoder
                server->publish(canvas, faces.newest_unseen_source());
            }
            write_frame(canvas);
            frame_ms.push_back(ms_since(t0));
            const std::size_t measured = latency_ms.size();
            faces.shown(latency_ms);
            log_frame(latency_ms.size() > measured ? std::optional(latency_ms[measured])
                                                   : std::nullopt);
            dirty = false;
        } else {
            repeat_frame();  // a slot with no new pose
            log_frame(std::nullopt);
        }
        ++written;
        // Slots that passed while this frame was drawn repeat it (at most a second of them at
        // once; an output slower than real time drops the rest rather than fall ever further
        // behind), so a slow player's video lasts as long as the stream and stays in sync.
        const std::int64_t missed = slots_started(Clock::now()) - written;
        if (missed >= 1) {
            std::int64_t fill =
                    std::min<std::int64_t>(missed, static_cast<std::int64_t>(std::ceil(fps)));
            if (o.duration_s > 0) {  // never more slots than the run lasts
                fill = std::min<std::int64_t>(
                        fill, static_cast<std::int64_t>(o.duration_s * fps) + 1 - written);
            }
            for (std::int64_t i = 0; i < fill && (o.max_frames == 0 || written < o.max_frames);
                 ++i) {
                repeat_frame();
                log_frame(std::nullopt);
                ++written;
                ++repeated;
            }
            slots_dropped += std::max<std::int64_t>(0, slots_started(Clock::now()) - written);
        }
        tell_server(written);
    }
    if (sink && sink->closed()) {
        FAP_LOG(log, Warn,
                "standard output was closed by its reader after " << written
                                                                  << " frames: the run ends");
    }
    if (receiver.secure()) {
        const auto rejected = fap::transport::security_rejections();
        FAP_LOG(log, Info,
                "DDS Security refused " << rejected.participants << " remote participant(s) ("
                                        << rejected.events << " log lines)");
    }
    RenderStats s = summarise(render_ms, frame_ms, ms_since(t_start) / 1000.0);
    s.frames = written;
    s.frames_repeated = repeated;
    s.samples_received = receiver.samples_received();
    s.samples_malformed = receiver.samples_malformed();
    s.samples_clamped = faces.clamped();
    s.frames_decoded = receiver.frames_decoded();
    s.faces_with_several_writers = several_writers;
    s.faces = receiver.faces();
    for (const auto& [id, f] : s.faces) {
        s.frames_lost += f.lost;
    }
    s.latency_ms = fap::percentiles_of(latency_ms);
    s.fps = s.wall_s > 0 ? s.frames / s.wall_s : 0;
    s.nothing_arrived = s.frames_decoded == 0;
    if (server) {
        const ServeFigures f = server->figures();
        s.serve = ServeCounts{server->url(),     f.parts_published, f.pictures_encoded,
                              f.parts_served,    f.parts_skipped,   f.viewers_total,
                              f.viewers_refused, f.viewers_peak,    f.served_latency_ms,
                              f.encode_ms};
        FAP_LOG(log, Info,
                "served " << f.parts_served << " parts to " << f.viewers_total << " viewer(s) ("
                          << f.viewers_refused << " refused); source -> served median "
                          << f.served_latency_ms.median << " ms, p99 " << f.served_latency_ms.p99
                          << " ms over " << f.served_latency_ms.count << " pictures");
    }
    if (s.nothing_arrived) {
        FAP_LOG(log, Warn,
                "nothing arrived: no frame of "
                        << (o.face_id.empty() ? std::string("any face")
                                              : "face '" + o.face_id + "'")
                        << " in " << s.wall_s << " s on DDS domain " << o.domain << " ("
                        << s.samples_received << " samples"
                        << (s.samples_malformed > 0 ? ", every one malformed" : "")
                        << "); is a tracker_node --publish running with the same --domain"
                        << (o.face_id.empty() ? "" : " and --face-id")
                        << (o.secure_dir.empty() ? "" : " and a permitted --secure identity")
                        << "? (exit status " << kExitNothingArrived << ")");
    }
    // Every output is complete before any is renamed, so a failure of one leaves none.
    files.add(sink);
    if (recording) {
        files.add([&] { recording->finish(receiver); }, [&] { recording->commit(); });
    }
    files.add(frame_log);
    files.add([&] { stats_out.finish(s); }, [&] { stats_out.commit(); });
    files.commit();
    return s;
}

}  // namespace player::detail
