// SPDX-License-Identifier: MIT
// player_node's options and offline loop: .fap file -> deform -> render -> PNG frames or video.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "fap/latency.hpp"
#include "fap/program/log.hpp"
#include "fap/run_files.hpp"
#include "player/renderer.hpp"

namespace player {

/// Everything player_node can be told on its command line (defaults as in --help).
struct PlayerOptions {
    std::filesystem::path fap_file;  ///< --fap: animation to render offline
    /// --out: DIR (frame_00000.png ...), x.mp4, x.avi, or - (YUV4MPEG2 on standard output)
    std::filesystem::path out;
    int width = 640;  ///< --size WxH, 16..4096 each
    int height = 480;
    std::filesystem::path model;           ///< --model head.glb; empty = the built-in head
    std::filesystem::path export_model;    ///< --export-model head.glb: write the head and exit
    std::filesystem::path stats_json;      ///< --stats-json FILE
    std::optional<double> fps;             ///< --fps: video frame rate override (default: file's)
    std::filesystem::path texture;         ///< --texture photo.png (clone mode)
    std::filesystem::path texture_points;  ///< --texture-points points.json (clone mode)
    int msaa = 4;                          ///< --msaa 0|2|4; 0 (smoothed) is --live's default
    bool full_mesh = false;                ///< --full-mesh: draw every triangle (no render LOD)
    bool progress = true;  ///< --no-progress turns the bar off (it is tty-only anyway)
    fap::program::LogLevel log_level = fap::program::LogLevel::Info;  ///< --log-level
    // Live mode (--live): frames arrive over DDS (loopback-only unless --dds-config says else).
    bool live = false;                 ///< --live: subscribe instead of reading --fap
    std::string face_id;               ///< --face-id: one face; empty = all faces in a grid
    std::filesystem::path dds_config;  ///< --dds-config: Cyclone XML file
    int domain = 0;                    ///< --domain 0..230
    std::filesystem::path secure_dir;  ///< --secure DIR: DDS Security files; empty = off
    double duration_s = 0;             ///< --duration: stop after this many seconds (0 = no limit)
    int max_frames = 0;  ///< --frames: stop after this many output frames (0 = no limit)
    bool neutral_when_gone = false;  ///< --on-gone neutral|hold: pose of a face whose writer left
    bool reliable = false;           ///< --reliable: every frame (default: newest, best effort)
    bool no_render = false;  ///< --no-render: receive and decode (and record) only, no GL at all
    std::filesystem::path record_fap;  ///< --record-fap: the frames of one face as they arrived
    std::filesystem::path frame_log;   ///< --frame-log: CSV, a row per video frame (or decoded one)
    /// --serve [HOST:]PORT: the page, /stream.mjpg and /stats.json over HTTP; port -1 = off
    std::string serve_host = "127.0.0.1";
    int serve_port = -1;
    int max_viewers = 32;  ///< --max-viewers: streams open at once (one more gets a 503)
    std::string help;      ///< non-empty when --help was given: print it, exit 0
};

/// Every file a run of `o` reads (--fap, --model, --texture, --texture-points, --dds-config) and
/// writes (--out, --stats-json, --record-fap, --frame-log, --export-model), for fap::RunFiles's
/// checks and commit.
[[nodiscard]] fap::RunFiles run_files(const PlayerOptions& o);

/// Parses argv. Throws fap::UsageError naming the flag, the value and what was expected
/// (e.g. "--size must be WxH with 16..4096, got 'abc'"). Never prints, never exits.
[[nodiscard]] PlayerOptions parse_player_options(int argc, const char* const* argv);

/// Live: what the stream of one face did (the stats' "faces").
struct FaceStreamCounts {
    bool coded = false;          ///< it came on the coded stream (else the raw FapStream)
    std::uint64_t received = 0;  ///< samples: raw frames or coded packets
    std::uint64_t lost = 0;      ///< frame (raw) or packet (coded) numbers that never came
    std::uint64_t resyncs = 0;   ///< coded: picked up again at an intra packet after a loss
    std::uint64_t skipped = 0;   ///< coded: packets dropped while waiting for an intra packet
};

/// Live --serve: what the HTTP stream did over the whole run.
struct ServeCounts {
    std::string url;                     ///< http://HOST:PORT/
    std::uint64_t parts_published = 0;   ///< stream parts, one a tick once a picture is encoded
    std::uint64_t pictures_encoded = 0;  ///< JPEG encodings (once a new picture, when watched)
    std::uint64_t parts_served = 0;      ///< parts written to viewers, all viewers together
    std::uint64_t parts_skipped = 0;     ///< parts slow viewers missed (they got a newer one)
    std::uint64_t viewers_total = 0;
    std::uint64_t viewers_refused = 0;  ///< 503: --max-viewers streams were open
    int viewers_peak = 0;
    /// A picture's source time -> written to a viewer's socket, once per picture and viewer.
    fap::Percentiles served_latency_ms;
    fap::Percentiles encode_ms;
};

/// What a run measured. Times are per frame in milliseconds.
struct RenderStats {
    int frames = 0;           ///< frames written (live: one per tick of --fps)
    int frames_repeated = 0;  ///< live: ticks missed while rendering, filled with the last image
    std::uint64_t samples_received = 0;   ///< live: FAP samples taken from DDS (every face)
    std::uint64_t samples_malformed = 0;  ///< live: dropped by the transport (bad wire format)
    /// had values beyond the FAP table, clamped: live samples; offline frames (frames_clamped)
    std::uint64_t samples_clamped = 0;
    /// live: faces whose samples came from two or more publishers at once (one face id used by
    /// two trackers: their frames interleave)
    std::uint64_t faces_with_several_writers = 0;
    std::uint64_t frames_decoded = 0;  ///< live: face frames that came out of the samples
    std::uint64_t frames_lost = 0;     ///< live: every face's lost, added up
    /// Live: a frame's source time -> its image written (the sink's write returned), or with
    /// --no-render -> decoded (and recorded). Frames without a source time are not counted.
    fap::Percentiles latency_ms;
    std::map<std::string, FaceStreamCounts> faces;  ///< live, per face id
    double render_ms_median = 0;                    ///< deform + draw + readback
    double render_ms_p99 = 0;
    double frame_ms_median = 0;        ///< render plus encoding/writing the frame
    double wall_s = 0;                 ///< whole loop
    double fps = 0;                    ///< frames / wall_s
    double render_fps = 0;             ///< 1000 / mean render time
    double camera_focal_px = 0;        ///< offline: the render's focal length (0: no camera)
    std::optional<ServeCounts> serve;  ///< live with --serve
    /// live: no face frame came out of the stream for the whole run (no tracker, a --face-id
    /// nobody publishes, a domain or identity that matches none): player_node then exits with
    /// kExitNothingArrived, its stats' latency_ms values are null (count 0) and --record-fap
    /// writes no file.
    bool nothing_arrived = false;
};

/// player_node's exit status for a live run in which nothing arrived (RenderStats's
/// nothing_arrived); its outputs (video, --stats-json, --frame-log) are written all the same.
inline constexpr int kExitNothingArrived = 3;

/// Runs the mode the options select (export the model, render --fap to --out, or --live: render
/// DDS frames at --fps until --frames/--duration or SIGINT/SIGTERM) and returns the stats
/// (frames = 0 for --export-model). Frames are drawn by renderers from `factory`
/// (player_node: make_offscreen_renderer; tests: a NullRenderer). Messages go to `log`; the
/// progress bar goes to stderr when it is a terminal and `log` shows info.
/// Throws fap::InputError for bad files, std::runtime_error for render/encode failures, and
/// fap::program::Stopped when SIGINT/SIGTERM stop an offline render before its last frame (a live
/// run stopped commits what it has); on a throw no output is left under the final name, nor a
/// partial.
RenderStats run_player(const PlayerOptions& options, const fap::program::Log& log,
                       const RendererFactory& factory);

}  // namespace player
