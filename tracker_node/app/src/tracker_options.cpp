// SPDX-License-Identifier: MIT
// parse_tracker_options: CLI11 definitions plus the range and consistency checks CLI11 cannot do.
#include "tracker_app/tracker_options.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>
#include <map>
#include <sstream>
#include <vector>

#include "fap/error.hpp"
#include "fap/fap_codec.hpp"
#include "fap/media/video_file_writer.hpp"
#include "fap/program/shared_flags.hpp"
#include "points_out.hpp"

namespace tracker::app {
namespace {

// CLI11 says "Could not convert: --x = abc"; say what was expected as well.
std::string conversion_hint(const std::string& what,
                            const std::map<std::string, std::string>& kinds) {
    for (const auto& [flag, kind] : kinds) {
        if (what.find(flag + " ") != std::string::npos ||
            what.find(flag + "=") != std::string::npos) {
            return what + " (expected " + kind + ")";
        }
    }
    return what;
}

}  // namespace

bool is_fap_input(const std::string& input) {
    std::string ext = std::filesystem::path(input).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext == ".fap";
}

fap::RunFiles run_files(const TrackerNodeOptions& o) {
    fap::RunFiles files;
    if (o.input.rfind("camera:", 0) != 0) {
        files.input("--input", o.input);
    }
    files.input("--init", o.init_path);
    files.input("--dds-config", o.dds_config);
    files.output("--init-out", o.init_out);
    files.output("--fap-out", o.fap_out);
    files.output("--track-out", o.track_out);
    files.output("--overlay", o.overlay, fap::OutputKind::File);
    files.output("--stats-json", o.stats_json);
    files.output("--points-out", o.points_out);
    if (!o.points_out.empty()) {
        files.output("--points-out's image", neutral_image_path(o.points_out),
                     fap::OutputKind::File);
    }
    return files;
}

TrackerNodeOptions parse_tracker_options(int argc, const char* const* argv) {
    TrackerNodeOptions o;
    CLI::App app{
            "tracker_node: tracks the features of one face in a video and turns them into MPEG-4 "
            "FAPs (file and/or Cyclone DDS on loopback); or replays a .fap file onto DDS.",
            "tracker_node"};
    app.set_help_flag("-h,--help", "Print this help and exit");
    std::string init_path, init_out, fap_out, track_out, overlay, stats_json, points_out,
            dds_config, secure_dir;
    std::string log_level = "info";
    app.add_option(
               "-i,--input", o.input,
               "Video file (mp4, webm, avi, ...), folder of images (sorted by name), camera:N, or "
               "a .fap file to replay onto DDS (with --publish, paced at its frame rate)")
            ->required();
    auto* init = app.add_option("--init", init_path, "Init boxes JSON (see docs/tracker-node.md)");
    auto* autoi =
            app.add_flag("--auto-init", o.auto_init,
                         "Find the init boxes (Haar face + eye search) on the first frame the next "
                         "frames confirm (a smeared or changing start is passed over, its "
                         "frames reported lost)");
    init->excludes(autoi);
    app.add_option("--init-out", init_out, "Write the init boxes used to this JSON file");
    app.add_option("--face-id", o.face_id,
                   "Face id: DDS key and .fap name (1..64 printable ASCII, no spaces)")
            ->capture_default_str();
    app.add_option("--fap-out", fap_out,
                   "Write the FAPs as an ASCII .fap file (recorded frame by frame into "
                   "NAME.partial-PID-N.fap; after a crash `fap_tool recover` turns that into a "
                   ".fap)");
    app.add_option("--track-out", track_out,
                   "Write per-frame pixel positions, head yaw/pitch/roll (degrees) and pose state "
                   "as CSV");
    app.add_option("--overlay", overlay,
                   "Write the input video with the tracked features and the head axes drawn");
    app.add_option("--stats-json", stats_json, "Write run statistics (frames, fps, lost) as JSON");
    app.add_option("--points-out", points_out,
                   "Write the neutral face's feature points (player texture-points JSON, plus the "
                   "neutral frame image next to it)");
    app.add_option("--max-frames", o.max_frames, "Stop after this many frames (0 = all)")
            ->capture_default_str();
    app.add_option("--start-frame", o.start_frame, "Skip this many input frames first")
            ->capture_default_str();
    app.add_option("--fps", o.fps, "Frame rate to assume (0 = the input's own, else 25)")
            ->capture_default_str();
    app.add_flag("--realtime", o.realtime,
                 "Pace the frames at the frame rate, as a camera would (for a file or folder)");
    app.add_flag("--smooth", o.smooth,
                 "One-euro filter on the FAPs: less jitter, no lag on fast motion (default: raw; "
                 "the head angles 48-50 are always smoothed by the head pose)");
    bool no_head_pose = false;
    app.add_flag("--no-head-pose", no_head_pose,
                 "Do not estimate the head's yaw and pitch (FAPs 48/49 unmasked; the other FAPs "
                 "measured in the image plane, roll from the pupil line)");
    app.add_option("--focal", o.focal_px,
                   "Camera focal length in pixels for the head pose (0 = the frame's width, a "
                   "webcam's ~53 degree field of view)")
            ->check(CLI::Range(0.0, 1e6))
            ->capture_default_str();
    std::string neutral_yaw = "0";
    app.add_option("--neutral-yaw", neutral_yaw,
                   "The first frame's turn from the camera in degrees, -25..25 (+ to the "
                   "subject's left, as FAP 49), which shapes the head model; auto: measured from "
                   "the face's symmetry (logged at info; docs/eval.md has what it does to the "
                   "figures)")
            ->capture_default_str();
    app.add_flag("--publish", o.publish, "Publish the face description and FAP frames over DDS");
    std::string wire = "coded";
    app.add_option("--wire", wire,
                   "What --publish sends: coded (CodedStream, the MPEG-4 style FAP coder: 8-30 "
                   "bytes a frame) or raw (FapStream, every value as an int32: 312 bytes)")
            ->capture_default_str();
    app.add_option("--intra-period", o.intra_period,
                   "Coded: an intra packet every N frames, where a player that lost packets starts "
                   "again (0 = only the first; a player that joins gets one at once anyway)")
            ->capture_default_str();
    app.add_option("--fap-quant", o.fap_quant,
                   "Coded: MPEG-4 fap_quant 0..31, the quantiser step of FAP k is fap_quant x "
                   "QP(k) (0 = lossless)")
            ->capture_default_str();
    app.add_flag("--loop", o.loop, "With a .fap --input: play it again and again (a soak test)");
    fap::program::add_dds_options(app, o.domain, dds_config);
    fap::program::add_secure_option(app, secure_dir);
    app.add_option("--wait-readers", o.wait_readers,
                   "Before the first frame, wait up to 10 s for this many stream readers (players)")
            ->capture_default_str();
    fap::program::add_log_level_option(app, log_level);

    try {
        app.parse(argc, argv);
        o.head_pose = !no_head_pose;
    } catch (const CLI::CallForHelp&) {
        o.help = app.help();
        return o;
    } catch (const CLI::ParseError& e) {
        throw fap::UsageError(conversion_hint(e.what(), {{"--max-frames", "an integer >= 0"},
                                                         {"--start-frame", "an integer >= 0"},
                                                         {"--fps", "a number"},
                                                         {"--focal", "a number >= 0"},
                                                         {"--domain", "an integer 0..230"},
                                                         {"--wait-readers", "an integer >= 0"},
                                                         {"--intra-period", "an integer >= 0"},
                                                         {"--fap-quant", "an integer 0..31"}}) +
                              " (see --help)");
    }

    auto usage = [](const std::string& msg) { throw fap::UsageError(msg); };
    if (o.input.empty()) {
        usage("--input must not be empty");
    }
    const bool replay = is_fap_input(o.input);
    if (init_path.empty() && !o.auto_init && !replay) {
        usage("need --init FILE or --auto-init to know where the face is");
    }
    if (o.max_frames < 0) {
        usage("--max-frames must be >= 0 (0 = all), got " + std::to_string(o.max_frames));
    }
    if (o.start_frame < 0) {
        usage("--start-frame must be >= 0, got " + std::to_string(o.start_frame));
    }
    if (!(o.fps == 0 || (o.fps >= 1 && o.fps <= 240))) {
        std::ostringstream os;
        os << "--fps must be 0 (input's rate) or in [1,240], got " << o.fps;
        usage(os.str());
    }
    fap::program::check_dds_options(app, o.domain, dds_config);
    fap::program::check_secure_option(app, secure_dir);
    if (o.wait_readers < 0 || o.wait_readers > 100) {
        usage("--wait-readers must be in [0,100], got " + std::to_string(o.wait_readers));
    }
    if (o.wait_readers > 0 && !o.publish) {
        usage("--wait-readers " + std::to_string(o.wait_readers) + " needs --publish");
    }
    if (wire != "coded" && wire != "raw") {
        usage("--wire must be coded or raw, got '" + wire + "'");
    }
    o.wire = wire == "raw" ? Wire::Raw : Wire::Coded;
    if (o.intra_period < 0 || o.intra_period > 100000) {
        usage("--intra-period must be in [0,100000], got " + std::to_string(o.intra_period));
    }
    if (o.fap_quant < 0 || o.fap_quant > fap::kMaxFapQuant) {
        usage("--fap-quant must be in [0,31], got " + std::to_string(o.fap_quant));
    }
    for (const char* flag : {"--wire", "--intra-period", "--fap-quant"}) {
        if (app.count(flag) > 0 && !o.publish) {
            usage(std::string(flag) + " needs --publish");
        }
    }
    for (const char* flag : {"--intra-period", "--fap-quant"}) {
        if (app.count(flag) > 0 && o.wire == Wire::Raw) {
            usage(std::string(flag) + " codes the stream: it needs --wire coded, not raw");
        }
    }
    fap::program::check_face_id_option(o.face_id);
    o.log_level = fap::program::parse_log_level_option(log_level);
    if (!dds_config.empty() && !o.publish) {
        usage("--dds-config '" + dds_config + "' needs --publish");
    }
    if (!secure_dir.empty() && !o.publish) {
        usage("--secure '" + secure_dir + "' needs --publish");
    }

    // Empty values ("--fap-out ''") would silently mean "not requested": reject them.
    const std::vector<std::pair<const char*, std::string*>> paths{
            {"--init", &init_path},       {"--init-out", &init_out}, {"--fap-out", &fap_out},
            {"--track-out", &track_out},  {"--overlay", &overlay},   {"--stats-json", &stats_json},
            {"--points-out", &points_out}};
    for (const auto& [flag, value] : paths) {
        if (app.count(flag) > 0 && value->empty()) {
            usage(std::string(flag) + " needs a file name, got ''");
        }
    }
    o.init_path = init_path;
    o.init_out = init_out;
    o.fap_out = fap_out;
    o.track_out = track_out;
    o.overlay = overlay;
    o.stats_json = stats_json;
    o.points_out = points_out;
    o.dds_config = dds_config;
    o.secure_dir = secure_dir;
    if (neutral_yaw == "auto") {
        o.neutral_yaw_deg.reset();
    } else {
        double deg = 0;
        const char* end = neutral_yaw.data() + neutral_yaw.size();
        const auto [stop, ec] = std::from_chars(neutral_yaw.data(), end, deg);
        if (ec != std::errc() || stop != end || !(deg >= -25 && deg <= 25)) {
            usage("--neutral-yaw '" + neutral_yaw +
                  "': expected auto or a number of degrees -25..25 (see --help)");
        }
        o.neutral_yaw_deg = deg;
    }

    if (replay) {
        // A .fap holds FAPs, no pictures: nothing to find a face in, track, draw or smooth.
        for (const char* flag :
             {"--init", "--auto-init", "--init-out", "--fap-out", "--track-out", "--overlay",
              "--points-out", "--smooth", "--no-head-pose", "--focal", "--neutral-yaw"}) {
            if (app.count(flag) > 0) {
                usage(std::string(flag) + " needs a video --input; '" + o.input +
                      "' is a .fap file, which tracker_node replays onto DDS");
            }
        }
        if (!o.publish) {
            usage("a .fap --input is replayed onto DDS: add --publish");
        }
    } else if (o.loop) {
        usage("--loop replays a .fap --input, not '" + o.input + "'");
    }
    if (!o.overlay.empty()) {
        if (const std::string why = fap::media::video_extension_error(o.overlay); !why.empty()) {
            usage("--overlay '" + o.overlay.string() + "': " + why);
        }
    }
    bool any_output = o.publish;
    for (const auto* p :
         {&o.init_out, &o.fap_out, &o.track_out, &o.overlay, &o.stats_json, &o.points_out}) {
        any_output = any_output || !p->empty();
    }
    // Two outputs on one file would overwrite each other at the final rename; an output on an
    // input would replace it.
    run_files(o).check_names();
    if (!any_output) {
        usage("nothing to do: give at least one of --fap-out, --track-out, --overlay, "
              "--stats-json, --points-out, --init-out or --publish");
    }
    return o;
}

}  // namespace tracker::app
