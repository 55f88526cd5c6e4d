// SPDX-License-Identifier: MIT
// run_replay: a .fap file onto DDS at its own frame rate (tracker_node --input anim.fap --publish).
#include <chrono>
#include <cmath>
#include <optional>
#include <thread>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/fap_file.hpp"
#include "fap/fapu.hpp"
#include "fap/latency.hpp"
#include "fap/program/stop_signals.hpp"
#include "fap/run_files.hpp"
#include "fap_publisher.hpp"
#include "tracker_app/run_tracker.hpp"
#include "tracker_app/tracker_options.hpp"

namespace tracker::app {

RunStats run_replay(const TrackerNodeOptions& o, const fap::program::Log& log) {
    using Clock = std::chrono::steady_clock;
    const Clock::time_point t_start = Clock::now();
    fap::RunFiles files = run_files(o);
    files.check();
    if (!o.secure_dir.empty()) {
        FapPublisher::check_secure_dir(o.secure_dir);
    }
    const fap::FapAnimation anim = fap::read_fap_file(o.input);
    const auto count = static_cast<std::int64_t>(anim.frames.size());
    if (o.start_frame >= count) {
        throw fap::InputError("--start-frame " + std::to_string(o.start_frame) + ": '" + o.input +
                              "' has only " + std::to_string(count) + " frames");
    }
    std::optional<fap::AtomicFile> stats_file;
    if (!o.stats_json.empty()) {
        stats_file.emplace(o.stats_json);
    }
    RunStats stats;
    stats.fps = o.fps > 0 ? o.fps : anim.fps;
    // A .fap names no face: describe it with the face the player draws by default.
    const fap::FeaturePointSet& neutral = fap::reference_neutral_points();
    FapPublisher publisher(static_cast<std::uint32_t>(o.domain), o.dds_config, o.secure_dir,
                           o.face_id, fap::Fapu::from_neutral(neutral), neutral, stats.fps,
                           wire_codec(o), o.wait_readers, log);
    FAP_LOG(log, Info,
            "replaying '" << o.input << "': " << count << " frames at " << stats.fps << " frames/s"
                          << (o.loop ? ", looped" : ""));

    // Frames are numbered on from the file's first number, across loops too, so a receiver sees
    // one stream without gaps; each one's source time is when it is due.
    const std::uint32_t first_number =
            anim.frames[static_cast<std::size_t>(o.start_frame)].frame_number;
    const Clock::time_point t_loop = Clock::now();
    const std::int64_t source_t0 = fap::source_time_now_ns();
    std::int64_t k = o.start_frame;
    for (std::int64_t i = 0; o.max_frames == 0 || i < o.max_frames; ++i, ++k) {
        if (k == count) {
            if (!o.loop) {
                break;
            }
            k = 0;
        }
        if (fap::program::stop_requested()) {
            FAP_LOG(log, Warn, "stopped by a signal after " << i << " frames");
            break;
        }
        const double due_s = static_cast<double>(i) / stats.fps;
        std::this_thread::sleep_until(t_loop + std::chrono::duration_cast<Clock::duration>(
                                                       std::chrono::duration<double>(due_s)));
        fap::FapFrame frame = anim.frames[static_cast<std::size_t>(k)];
        frame.frame_number = first_number + static_cast<std::uint32_t>(i);
        frame.timestamp_ns = source_t0 + std::llround(due_s * 1e9);
        if (publisher.publish(frame)) {
            ++stats.frames_published;
        } else {
            ++stats.frames_dropped;
        }
        if (const auto ms = fap::ms_since_source(frame.timestamp_ns)) {
            stats.publish_latency_ms.push_back(*ms);
        }
        if (publisher.warn_if_face_id_shared(log)) {
            stats.face_id_shared = true;
        }
        ++stats.frames;
    }
    stats.wall_seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
    stats.coded = publisher.coded_counts();
    if (stats_file) {
        stats_file->stream() << format_stats_json(stats, o);
    }
    files.add(stats_file);
    files.commit();
    FAP_LOG(log, Info,
            "done: " << stats.frames_published << " frames published, " << stats.frames_dropped
                     << " dropped");
    return stats;
}

}  // namespace tracker::app
