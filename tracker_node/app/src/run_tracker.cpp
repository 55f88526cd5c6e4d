// SPDX-License-Identifier: MIT
// run_tracker: the node's loop; all algorithm work is tracker_core's, all I/O is the adapters'.
#include "tracker_app/run_tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/fap_file.hpp"
#include "fap/latency.hpp"
#include "fap/media/video_check.hpp"
#include "fap/media/video_file_writer.hpp"
#include "fap/program/stop_signals.hpp"
#include "fap/run_files.hpp"
#include "fap_publisher.hpp"
#include "overlay.hpp"
#include "points_out.hpp"
#include "track_csv.hpp"
#include "tracker/face_tracker.hpp"
#include "tracker/fap_smoother.hpp"
#include "tracker/init_boxes.hpp"
#include "video_source.hpp"

namespace tracker::app {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A face cannot be found where the frame is flat (a black or blank video, a covered camera):
// every energy is zero there and the tracker would "track" noise. A few grey levels of spread
// in each pupil box and the mouth box is the least a face gives.
void require_contrast(const InitBoxes& b, const cv::Mat& gray, const TrackerNodeOptions& o,
                      std::int64_t frame) {
    constexpr double kMinStdDev = 2.0;
    for (const auto& [name, box] :
         {std::pair{"left_pupil", b.left_pupil}, std::pair{"right_pupil", b.right_pupil},
          std::pair{"mouth", b.mouth}}) {
        cv::Scalar mean;
        cv::Scalar dev;
        cv::meanStdDev(gray(box & cv::Rect(0, 0, gray.cols, gray.rows)), mean, dev);
        if (dev[0] < kMinStdDev) {
            throw fap::InputError("frame " + std::to_string(frame) + " of '" + o.input +
                                  "' is flat in the " + name + " box (grey level " +
                                  std::to_string(static_cast<int>(mean[0])) +
                                  ", no contrast): no face to track there");
        }
    }
}

// The grey level below which a fraction `q` of the pixels of `r` (clipped to the frame) lie.
double grey_quantile(const cv::Mat& gray, cv::Rect r, double q) {
    r &= cv::Rect(0, 0, gray.cols, gray.rows);
    if (r.empty()) {
        return 0;
    }
    std::vector<uchar> v;
    v.reserve(static_cast<std::size_t>(r.area()));
    for (int y = r.y; y < r.br().y; ++y) {
        const uchar* row = gray.ptr<uchar>(y);
        v.insert(v.end(), row + r.x, row + r.br().x);
    }
    const auto k =
            std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
}

// Boxes on something that is not the face they were made for (upright boxes on an upside-down
// copy of their video) put the pupil boxes on hair, brows or skin, which the tracker would then
// "track" with full confidence. A pupil is the darkest part of a face: the darkest tenth of
// each pupil box is at most 60 % of the skin's grey level (the nose box's median or, where that
// is in shadow, the median of the skin below the eye). On the project's clips it is 27-35 %;
// with their boxes on the clips upside down or flipped, at least one pupil is at 70-93 %.
void require_pupils(const InitBoxes& b, const cv::Mat& gray, const TrackerNodeOptions& o,
                    std::int64_t frame) {
    constexpr double kMaxPupilToSkin = 0.6;
    const double nose = grey_quantile(gray, b.nose, 0.5);
    for (const auto& [name, box] :
         {std::pair{"left_pupil", b.left_pupil}, std::pair{"right_pupil", b.right_pupil}}) {
        const cv::Rect cheek(box.x, box.y + box.height * 3 / 2, box.width, box.height);
        const double skin = std::max(nose, grey_quantile(gray, cheek, 0.5));
        const double pupil = grey_quantile(gray, box, 0.1);
        if (pupil > kMaxPupilToSkin * skin) {
            std::ostringstream os;
            os << "frame " << frame << " of '" << o.input << "': no dark pupil in the " << name
               << " box " << box << " (its darkest tenth is grey " << pupil
               << ", the skin around it " << skin << "; a pupil is at most "
               << static_cast<int>(kMaxPupilToSkin * 100)
               << " % of the skin): the boxes do not fit this face (a video upside down or of "
                  "another face? boxes made on another video?)";
            throw fap::InputError(os.str());
        }
    }
}

// --init: the boxes file, checked against the start frame.
InitBoxes boxes_from_file(const TrackerNodeOptions& o, const cv::Mat& gray, std::int64_t frame) {
    InitBoxes b = load_init_boxes(o.init_path);
    try {
        validate_init_boxes(b, gray.size());
    } catch (const fap::InputError& e) {
        throw fap::InputError("--init '" + o.init_path.string() + "' on '" + o.input +
                              "': " + e.what());
    }
    require_contrast(b, gray, o, frame);
    require_pupils(b, gray, o, frame);
    return b;
}

// --auto-init: reads on from the start frame (in `bgr`) until AutoInitPicker has chosen the
// frame to start on; returns the frames read (BGR, the start frame first) and sets `at` to the
// chosen one's index among them and `boxes` to its boxes.
std::vector<cv::Mat> auto_init_frames(const TrackerNodeOptions& o, VideoSource& source,
                                      const cv::Mat& bgr, std::size_t& at, InitBoxes& boxes) {
    AutoInitPicker picker;
    std::vector<cv::Mat> read{bgr.clone()};
    cv::Mat gray, next;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    while (!picker.offer(gray)) {
        if (!source.read(next)) {
            picker.finish();
            break;
        }
        read.push_back(next.clone());
        cv::cvtColor(next, gray, cv::COLOR_BGR2GRAY);
    }
    if (!picker.boxes()) {
        throw fap::InputError(
                "--auto-init found no frontal face with two eyes on frames " +
                std::to_string(o.start_frame) + "-" +
                std::to_string(o.start_frame + static_cast<std::int64_t>(read.size()) - 1) +
                " of '" + o.input + "' (try --start-frame or --init boxes.json)");
    }
    at = static_cast<std::size_t>(picker.frame());
    boxes = *picker.boxes();
    return read;
}

}  // namespace

double RunStats::fps_tracking() const {
    return track_seconds > 0 ? static_cast<double>(frames) / track_seconds : 0;
}

double RunStats::fps_end_to_end() const {
    return wall_seconds > 0 ? static_cast<double>(frames) / wall_seconds : 0;
}

std::optional<fap::CodecConfig> wire_codec(const TrackerNodeOptions& o) {
    if (o.wire == Wire::Raw) {
        return std::nullopt;
    }
    fap::CodecConfig c;
    c.fap_quant = o.fap_quant;
    c.intra_period = o.intra_period;
    return c;
}

std::string format_stats_json(const RunStats& s, const TrackerNodeOptions& o) {
    nlohmann::ordered_json j;
    j["input"] = o.input;
    j["width"] = s.width;
    j["height"] = s.height;
    j["fps_stream"] = s.fps;
    j["frames"] = s.frames;
    j["frames_lost"] = s.frames_lost;
    j["frames_eye_closed"] = s.frames_eye_closed;
    j["frames_held"] = s.frames_held;
    j["frames_published"] = s.frames_published;
    j["frames_dropped"] = s.frames_dropped;
    j["input_truncated"] = s.input_frames_announced > 0;
    if (s.input_frames_announced > 0) {
        j["input_frames_announced"] = s.input_frames_announced;
    }
    j["face_id_shared"] = s.face_id_shared;
    j["track_seconds"] = s.track_seconds;
    j["wall_seconds"] = s.wall_seconds;
    j["fps_tracking"] = s.fps_tracking();
    j["fps_end_to_end"] = s.fps_end_to_end();
    if (o.publish) {
        j["wire"] = o.wire == Wire::Coded ? "coded" : "raw";
        const fap::Percentiles p = fap::percentiles_of(s.publish_latency_ms);
        j["publish_latency_ms"] = {
                {"median", p.median}, {"p99", p.p99}, {"max", p.max}, {"count", p.count}};
    }
    if (s.coded) {
        j["coded_packets"] = s.coded->packets;
        j["intra_packets"] = s.coded->intra;
        j["forced_intra_packets"] = s.coded->forced_intra;
        j["coded_payload_bytes_per_frame"] = s.coded->packets > 0
                                                     ? static_cast<double>(s.coded->bytes) /
                                                               static_cast<double>(s.coded->packets)
                                                     : 0.0;
    }
    return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

RunStats run_tracker(const TrackerNodeOptions& o, const fap::program::Log& log) {
    if (o.publish && !o.secure_dir.empty()) {
        FapPublisher::check_secure_dir(o.secure_dir);
    }
    const Clock::time_point t_start = Clock::now();
    // Every output name is checked before any work (an unwritable folder, a folder under a
    // file's name), and every output is put in place by `files` at the end.
    fap::RunFiles files = run_files(o);
    files.check();
    fap::media::quiet_library_logs(log.enabled(fap::program::LogLevel::Debug));
    std::unique_ptr<VideoSource> source = open_video_source(o.input);
    FAP_LOG(log, Info, "input " << source->describe());

    cv::Mat bgr;
    cv::Mat gray;
    for (std::int64_t i = 0; i < o.start_frame; ++i) {
        if (!source->read(bgr)) {
            throw fap::InputError("--start-frame " + std::to_string(o.start_frame) + ": '" +
                                  o.input + "' has only " + std::to_string(i) + " frames");
        }
    }
    if (!source->read(bgr)) {
        throw fap::InputError("'" + o.input + "' has no frame " + std::to_string(o.start_frame));
    }
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);

    RunStats stats;
    stats.width = bgr.cols;
    stats.height = bgr.rows;
    stats.fps = o.fps > 0 ? o.fps : (source->fps() > 0 ? source->fps() : 25.0);

    // --auto-init starts on the frame AutoInitPicker chooses (a smeared first frame is passed
    // over); the frames before it are reported lost, so the outputs still begin at the start
    // frame. The frames read ahead for the choice are tracked before any new one is read.
    InitBoxes boxes;
    std::vector<cv::Mat> read_ahead;
    std::size_t init_at = 0;
    if (o.auto_init) {
        read_ahead = auto_init_frames(o, *source, bgr, init_at, boxes);
        if (init_at > 0) {
            FAP_LOG(log, Info,
                    "--auto-init: frames " << o.start_frame << "-"
                                           << o.start_frame + static_cast<std::int64_t>(init_at) - 1
                                           << " gave no steady face (a smeared or changing "
                                              "picture); tracking starts on frame "
                                           << o.start_frame + static_cast<std::int64_t>(init_at));
        }
    } else {
        boxes = boxes_from_file(o, gray, o.start_frame);
    }
    TrackerOptions topt;
    topt.head_pose = o.head_pose;
    topt.focal_px = static_cast<float>(o.focal_px);
    topt.neutral_yaw_deg = o.neutral_yaw_deg
                                   ? std::optional<float>(static_cast<float>(*o.neutral_yaw_deg))
                                   : std::nullopt;
    cv::Mat init_gray = gray;
    if (init_at > 0) {
        cv::cvtColor(read_ahead[init_at], init_gray, cv::COLOR_BGR2GRAY);
    }
    FaceTracker tracker(boxes, init_gray, topt);
    // Every streamed output is opened first, so a bad name fails before anything is written.
    std::optional<fap::FapRecorder> recorder;
    if (!o.fap_out.empty()) {
        recorder.emplace(o.fap_out, o.face_id, stats.fps);
        if (recorder->partial_path() != o.fap_out) {  // not a device or a FIFO
            FAP_LOG(log, Info,
                    "recording to '" << recorder->partial_path().string()
                                     << "' until the end (after a crash, fap_tool recover "
                                        "turns it into a .fap)");
        }
    }
    std::unique_ptr<TrackCsvWriter> csv;
    if (!o.track_out.empty()) {
        csv = std::make_unique<TrackCsvWriter>(o.track_out);
    }
    std::unique_ptr<fap::media::VideoFileWriter> overlay;
    if (!o.overlay.empty()) {
        overlay = std::make_unique<fap::media::VideoFileWriter>(o.overlay, bgr.size(), stats.fps);
    }
    // The stats file is claimed up front so an unwritable name fails before the long run.
    std::optional<fap::AtomicFile> stats_file;
    if (!o.stats_json.empty()) {
        stats_file.emplace(o.stats_json);
    }
    // Outputs known now are written to temporaries now and put in place with the others.
    std::optional<fap::AtomicFile> init_file;
    if (!o.init_out.empty()) {
        init_file.emplace(o.init_out);
        init_file->stream() << format_init_boxes(tracker.boxes(), gray.size());
    }
    const fap::FeaturePointSet neutral = tracker.neutral_points();
    FapSmoother smoother;
    const fap::Fapu& fapu = tracker.fapu();
    FAP_LOG(log, Info,
            "neutral face: FAPU px ES0 " << fapu.es0 << " IRISD0 " << fapu.irisd0 << " ENS0 "
                                         << fapu.ens0 << " MNS0 " << fapu.mns0 << " MW0 "
                                         << fapu.mw0 << "; init vs tracked neutral up to "
                                         << tracker.neutral_rebase_px()
                                         << " px; the head model takes the neutral face as turned "
                                         << tracker.neutral_yaw_deg() << " deg from the camera");
    std::optional<PointsOutWriter> points;
    if (!o.points_out.empty()) {
        points.emplace(o.points_out, photo_points(tracker),
                       init_at > 0 ? read_ahead[init_at] : bgr);
    }

    std::unique_ptr<FapPublisher> publisher;
    if (o.publish) {
        publisher = std::make_unique<FapPublisher>(
                static_cast<std::uint32_t>(o.domain), o.dds_config, o.secure_dir, o.face_id, fapu,
                neutral, stats.fps, wire_codec(o), o.wait_readers, log);
    }
    const Clock::time_point t_loop = Clock::now();
    // Source times (fap/latency.hpp): a paced frame's is when it is due, so a regular stream
    // has regular timestamps (the coder spends no bits on them); any other frame's is when it
    // was read (the first, read before the init, when tracking starts).
    const std::int64_t source_t0 = fap::source_time_now_ns();
    std::int64_t read_at = source_t0;
    bool input_ended = false;  // the loop ended at the input's last frame (not --max-frames etc.)
    std::size_t ahead = 1;     // the next frame of read_ahead to track
    const auto read_next = [&] {
        if (ahead < read_ahead.size()) {
            bgr = read_ahead[ahead++];
            read_at = fap::source_time_now_ns();
            return true;
        }
        const bool more = source->read(bgr);
        read_at = fap::source_time_now_ns();
        input_ended = !more;
        return more;
    };
    Clock::time_point t_report = t_loop;
    do {
        if (o.max_frames > 0 && stats.frames >= o.max_frames) {
            break;
        }
        if (fap::program::stop_requested()) {
            FAP_LOG(log, Warn, "stopped by a signal after " << stats.frames << " frames");
            break;
        }
        if (stats.frames > 0) {
            cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
        }
        const auto frame = static_cast<std::uint32_t>(stats.frames);
        if (o.realtime) {
            std::this_thread::sleep_until(
                    t_loop + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(frame / stats.fps)));
        }
        const Clock::time_point t0 = Clock::now();
        const TrackResult r = frame < init_at ? TrackResult{} : tracker.track(gray);  // Lost
        fap::FapFrame faps = to_faps(r, neutral, fapu, tracker.neutral().eye_corners);
        if (o.smooth) {
            if (r.state == TrackState::Lost) {
                smoother.reset();  // the neutral face comes back at once
            } else {
                smoother.apply(faps, 1.0 / stats.fps);
            }
        }
        stats.track_seconds += seconds_since(t0);
        faps.frame_number = frame;
        faps.timestamp_ns =
                o.realtime ? source_t0 + std::llround(frame * 1e9 / stats.fps) : read_at;

        switch (r.state) {
            case TrackState::Lost:
                ++stats.frames_lost;
                break;
            case TrackState::EyeClosed:
                ++stats.frames_eye_closed;
                break;
            case TrackState::Held:
                ++stats.frames_held;
                break;
            case TrackState::Tracking:
                break;
        }
        // CSV and overlay count input frames, so they line up with ground truth and the video.
        const auto input_frame = static_cast<std::uint32_t>(o.start_frame) + frame;
        if (csv) {
            csv->write(input_frame, r);
        }
        if (overlay) {
            draw_overlay(bgr, r, tracker.boxes(), input_frame);
            overlay->write(bgr);
        }
        if (publisher) {
            if (publisher->publish(faps)) {
                ++stats.frames_published;
            } else {
                ++stats.frames_dropped;
            }
            if (const auto ms = fap::ms_since_source(faps.timestamp_ns)) {
                stats.publish_latency_ms.push_back(*ms);
            }
            if (publisher->warn_if_face_id_shared(log)) {
                stats.face_id_shared = true;
            }
        }
        if (recorder) {
            recorder->append(faps);
        }
        ++stats.frames;
        if (seconds_since(t_report) >= 5.0) {
            t_report = Clock::now();
            FAP_LOG(log, Info,
                    "frame " << stats.frames << ": tracking " << stats.fps_tracking()
                             << " fps, end to end "
                             << static_cast<double>(stats.frames) / seconds_since(t_loop)
                             << " fps, lost " << stats.frames_lost);
        }
    } while (read_next());
    // A file cut short (a copy that stopped, a damaged end) reads like a short one: compared
    // with its header's count (an estimate for some containers: a few frames or 1 % of slack).
    if (const long announced = source->frame_count(); input_ended && announced > 0) {
        const std::int64_t read = o.start_frame + stats.frames;
        if (read < announced - std::max<long>(2, announced / 100)) {
            stats.input_frames_announced = announced;
            FAP_LOG(log, Warn,
                    "'" << o.input << "' ended after " << read << " of the " << announced
                        << " frames its header announces: tracked up to the cut (a "
                           "truncated or damaged file?)");
        }
    }

    // Every output is complete and checked in its temporary before any is renamed, so a
    // failure of one (a full disk) leaves none of them, nor a temporary, behind. The stats are
    // finished last, so that their wall time includes closing the others.
    files.add(init_file);
    files.add(points);
    files.add(csv);
    files.add(overlay);
    files.add(recorder);
    if (publisher) {
        stats.coded = publisher->coded_counts();
    }
    files.add(
            [&] {
                stats.wall_seconds = seconds_since(t_start);
                if (stats_file) {
                    stats_file->stream() << format_stats_json(stats, o);
                    stats_file->finish();
                }
            },
            [&] {
                if (stats_file) {
                    stats_file->commit();
                }
            });
    files.commit();
    FAP_LOG(log, Info,
            "done: " << stats.frames << " frames, lost " << stats.frames_lost << ", eye closed "
                     << stats.frames_eye_closed << ", held " << stats.frames_held << "; tracking "
                     << stats.fps_tracking() << " fps, end to end " << stats.fps_end_to_end()
                     << " fps");
    return stats;
}

}  // namespace tracker::app
