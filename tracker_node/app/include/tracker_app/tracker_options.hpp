// SPDX-License-Identifier: MIT
// tracker_node's command line: a plain options struct and the pure parser that fills it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "fap/program/log.hpp"
#include "fap/run_files.hpp"

namespace tracker::app {

/// What --publish puts on DDS.
enum class Wire {
    Coded,  ///< CodedStream: fap::FapEncoder packets (8-30 bytes a frame)
    Raw,    ///< FapStream: every value as an int32 (312 bytes a frame)
};

/// Everything tracker_node was asked to do. Paths that are empty mean "not requested".
struct TrackerNodeOptions {
    std::string input;                 ///< video file, image folder, "camera:N" or a .fap to replay
    std::filesystem::path init_path;   ///< --init boxes.json (empty with --auto-init)
    bool auto_init = false;            ///< find the boxes on the first frame
    std::filesystem::path init_out;    ///< where to save the boxes used
    std::string face_id = "face0";     ///< the face's DDS key and .fap name
    std::filesystem::path fap_out;     ///< .fap file
    std::filesystem::path track_out;   ///< per-frame pixel track, CSV
    std::filesystem::path overlay;     ///< input video with the tracked features drawn
    std::filesystem::path stats_json;  ///< run statistics
    std::filesystem::path points_out;  ///< neutral feature points, player texture-points JSON
    std::int64_t max_frames = 0;       ///< 0 = until the input ends
    std::int64_t start_frame = 0;      ///< input frames skipped before tracking starts
    double fps = 0;                    ///< 0 = the input's own rate (25 when it has none)
    bool realtime = false;             ///< pace a file input at its frame rate (live demos)
    bool smooth = false;               ///< one-euro filter on the FAPs (--smooth)
    bool head_pose = true;             ///< estimate head yaw/pitch/roll (--no-head-pose: off)
    double focal_px = 0;               ///< camera focal length for the head pose, 0 = frame width
    std::optional<double> neutral_yaw_deg = 0.0;  ///< the neutral face's turn; nullopt: measured
    bool publish = false;                         ///< send over DDS (loopback only)
    Wire wire = Wire::Coded;                      ///< --wire coded|raw
    int intra_period = 25;             ///< --intra-period: coded, an intra packet every N frames
    int fap_quant = 1;                 ///< --fap-quant: coded, MPEG-4 fap_quant 0..31
    bool loop = false;                 ///< --loop: replay the .fap input again and again
    std::filesystem::path dds_config;  ///< Cyclone XML replacing the built-in loopback one
    std::int32_t domain = 0;           ///< DDS domain id, 0..230
    std::filesystem::path secure_dir;  ///< --secure DIR: DDS Security files; empty = off
    int wait_readers = 0;              ///< wait (up to 10 s) for this many stream readers
    fap::program::LogLevel log_level = fap::program::LogLevel::Info;
    std::optional<std::string> help;  ///< set when --help was given: print it, exit 0
};

/// True when `input` names a .fap file (by extension, any case): tracker_node replays it.
[[nodiscard]] bool is_fap_input(const std::string& input);

/// Every file a run of `o` reads (--input, --init, --dds-config) and writes (each output flag,
/// and the image --points-out writes beside its JSON), for fap::RunFiles's checks and commit.
[[nodiscard]] fap::RunFiles run_files(const TrackerNodeOptions& o);

/// Parses and validates the command line. Returns the options (with `help` set for --help).
/// Throws fap::UsageError naming the flag and the offending value for anything malformed:
/// unknown flags, non-numbers, out-of-range values, --init with --auto-init, no output at all,
/// two outputs that are one file or an output that is an input (run_files(o).check_names()).
[[nodiscard]] TrackerNodeOptions parse_tracker_options(int argc, const char* const* argv);

}  // namespace tracker::app
