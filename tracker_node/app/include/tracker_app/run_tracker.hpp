// SPDX-License-Identifier: MIT
// The tracker_node pipeline: source -> FaceTracker -> FAPs -> files / DDS, with run statistics.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fap/loss_recovery.hpp"
#include "fap/program/log.hpp"
#include "tracker_app/tracker_options.hpp"

namespace tracker::app {

/// What a run did; also the --stats-json content.
struct RunStats {
    std::int64_t frames = 0;             ///< frames tracked
    std::int64_t frames_lost = 0;        ///< state Lost
    std::int64_t frames_eye_closed = 0;  ///< state EyeClosed
    std::int64_t frames_held = 0;        ///< state Held
    std::int64_t frames_published = 0;
    std::int64_t frames_dropped = 0;  ///< publish() gave up (slow reliable reader)
    bool face_id_shared = false;      ///< another publisher of our --face-id was heard of
    double track_seconds = 0;         ///< time inside FaceTracker::track + to_faps
    double wall_seconds = 0;          ///< first decoded frame to last output written
    double fps = 0;                   ///< frame rate of the FAP stream
    int width = 0;                    ///< of the video input (0 for a .fap replay)
    int height = 0;
    /// Frames the input's header announces (0: it does not say); set when the input ended
    /// well before them (a truncated or damaged file, tracked to its cut), else 0.
    std::int64_t input_frames_announced = 0;
    /// --publish: each frame's source time -> its publish() returned, in ms.
    std::vector<double> publish_latency_ms;
    std::optional<fap::CodedStreamSender::Counts> coded;  ///< --wire coded: the coder's counts
    [[nodiscard]] double fps_tracking() const;            ///< frames / track_seconds
    [[nodiscard]] double fps_end_to_end() const;          ///< frames / wall_seconds
};

/// Runs the whole pipeline for `options` (validated by parse_tracker_options). Outputs appear
/// under their final names only when complete. Throws fap::InputError for bad input (unreadable
/// source, init boxes that do not fit, auto-init finding no face, unwritable outputs). While a
/// fap::program::StopOnSignals lives, SIGINT/SIGTERM end the run after the current frame, with
/// every output completed.
RunStats run_tracker(const TrackerNodeOptions& options, const fap::program::Log& log);

/// Replays the .fap --input onto DDS (what run_tracker does for one), paced at its frame rate:
/// each frame's source time is when it is due. The face description carries the player's
/// reference face (fap::reference_neutral_points). Throws fap::InputError for a bad file.
RunStats run_replay(const TrackerNodeOptions& options, const fap::program::Log& log);

/// The codec settings of --wire coded, or nullopt for --wire raw.
[[nodiscard]] std::optional<fap::CodecConfig> wire_codec(const TrackerNodeOptions& options);

/// The --stats-json text for `stats` of a run over `input` (`options` says what was published).
[[nodiscard]] std::string format_stats_json(const RunStats& stats,
                                            const TrackerNodeOptions& options);

}  // namespace tracker::app
