// SPDX-License-Identifier: MIT
// parse_player_options: player_node's command line (CLI11) as a pure function.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "fap/error.hpp"
#include "fap/program/shared_flags.hpp"
#include "player/live_server.hpp"
#include "player/player_app.hpp"

namespace player {
namespace {

bool parse_dim(std::string_view s, int& out) {
    const auto* end = s.data() + s.size();
    const auto r = std::from_chars(s.data(), end, out);
    return r.ec == std::errc() && r.ptr == end && out >= 16 && out <= 4096;
}

void parse_size(const std::string& text, PlayerOptions& o) {
    const auto x = text.find_first_of("xX");
    int w = 0, h = 0;
    if (x == std::string::npos || !parse_dim(std::string_view(text).substr(0, x), w) ||
        !parse_dim(std::string_view(text).substr(x + 1), h)) {
        throw fap::UsageError("--size must be WxH with 16..4096, got '" + text + "'");
    }
    o.width = w;
    o.height = h;
}

std::string lower_extension(const std::filesystem::path& path) {
    std::string e = path.extension().string();
    std::transform(e.begin(), e.end(), e.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return e;
}

// A name the player would not write as asked is refused before any work: an unknown extension
// must not quietly become a folder of PNGs, nor .obj become glTF, nor 641x481 become 640x480.
void check_output_names(const PlayerOptions& o) {
    if (o.out == "-") {
        if (o.width % 2 != 0 || o.height % 2 != 0) {
            throw fap::UsageError("--size " + std::to_string(o.width) + "x" +
                                  std::to_string(o.height) +
                                  ": --out - (YUV4MPEG2, 4:2:0) needs an even width and height");
        }
    } else if (!o.out.empty()) {
        const std::string e = lower_extension(o.out);
        const bool video = e == ".mp4" || e == ".avi";
        std::error_code ec;
        if (!video && !e.empty() && !std::filesystem::is_directory(o.out, ec)) {
            throw fap::UsageError("--out '" + o.out.string() + "': unknown extension '" + e +
                                  "', expected a directory (no extension), .mp4 or .avi");
        }
        if (video && (o.width % 2 != 0 || o.height % 2 != 0)) {
            throw fap::UsageError("--size " + std::to_string(o.width) + "x" +
                                  std::to_string(o.height) + ": a " + e +
                                  " video needs an even width and height");
        }
    }
    for (const auto& [flag, name] :
         {std::pair{"--export-model", &o.export_model}, std::pair{"--model", &o.model}}) {
        const std::string e = lower_extension(*name);
        if (!name->empty() && e != ".glb" && e != ".gltf") {
            throw fap::UsageError(std::string(flag) + " '" + name->string() +
                                  "': expected a .glb or .gltf file, got '" + e + "'");
        }
    }
}

}  // namespace

fap::RunFiles run_files(const PlayerOptions& o) {
    fap::RunFiles files;
    files.input("--fap", o.fap_file);
    files.input("--model", o.model);
    files.input("--texture", o.texture);
    files.input("--texture-points", o.texture_points);
    files.input("--dds-config", o.dds_config);
    const std::string e = lower_extension(o.out);
    if (o.out != "-") {  // standard output is no file of ours
        files.output("--out", o.out,
                     e == ".mp4" || e == ".avi" ? fap::OutputKind::File : fap::OutputKind::Folder);
    }
    files.output("--stats-json", o.stats_json);
    files.output("--record-fap", o.record_fap);
    files.output("--frame-log", o.frame_log);
    files.output("--export-model", o.export_model);
    return files;
}

PlayerOptions parse_player_options(int argc, const char* const* argv) {
    PlayerOptions o;
    CLI::App app{
            "player_node: renders MPEG-4 FAP animation on a 3-D face, headless (OSMesa).\n"
            "Offline: player_node --fap anim.fap --out DIR|out.mp4|out.avi|- [--size 640x480]\n"
            "Clone:   add --texture photo.png --texture-points points.json\n"
            "Live:    player_node --live --out DIR|out.mp4|- [--face-id ID] [--record-fap "
            "got.fap]\n"
            "         player_node --live --serve 127.0.0.1:8090 (watch at http://127.0.0.1:8090/)\n"
            "         (raw FapStream and coded CodedStream alike; --no-render: decode only)",
            "player_node"};
    app.footer("Exit status: 0 done; 1 bad input or a failure; 2 usage error; " +
               std::to_string(kExitNothingArrived) +
               " --live: nothing arrived (no frame of any face, or of --face-id, for the whole "
               "run; the video, --stats-json and --frame-log are written all the same, "
               "--record-fap is not)");
    std::string fap, out, size = "640x480", model, export_model, stats, texture, points;
    double fps = 0;
    app.add_option("--fap", fap, "Render this .fap file offline");
    app.add_option("--out", out,
                   "Output: a directory (frame_00000.png, ...), a .mp4 / .avi video, or - for "
                   "YUV4MPEG2 (y4m) on standard output (player_node ... --out - | ffmpeg -i - ...; "
                   "the log stays on stderr)");
    app.add_option("--size", size, "Image size WxH, each 16..4096")->capture_default_str();
    app.add_option("--model", model, "Face model glTF (.glb/.gltf) instead of the built-in head");
    app.add_option("--export-model", export_model,
                   "Write the built-in head as glTF (.glb/.gltf) and exit");
    app.add_option("--stats-json", stats,
                   "Write frames, render ms per frame (median, p99) and fps as JSON; offline also "
                   "the camera's focal length in pixels (camera_focal_px, for tracker_node "
                   "--focal), live the samples, losses and resyncs per face and the latency to "
                   "the pixel, with --serve the viewers and the latency source -> served");
    app.add_option("--fps", fps, "Video frame rate (default: the .fap file's)");
    app.add_option("--texture", texture, "Clone mode: frontal photo of the face to wear");
    app.add_option("--texture-points", points,
                   "Clone mode: the photo's MPEG-4 feature points (JSON, see docs/player.md)");
    app.add_option("--msaa", o.msaa,
                   "Anti-aliasing: 0 = no multisampling, the aliased edges smoothed (0.7-1.8 ms "
                   "at 640x480; the live default), 2 or 4 = MSAA samples (llvmpipe's most; about "
                   "3x the drawing; the offline default 4)");
    app.add_flag("--full-mesh", o.full_mesh,
                 "Draw every triangle of the head (by default the parts no FAP bends are drawn "
                 "simplified, within 0.4 mm, a clone's photo within half a texel)");
    std::string face_id, dds_config, secure_dir, on_gone = "hold";
    app.add_flag("--live", o.live, "Live mode: render the FAP frames published over DDS");
    app.add_option("--face-id", face_id, "Live: the one face to show (default: all faces, a grid)");
    fap::program::add_dds_options(app, o.domain, dds_config, "Live: ");
    fap::program::add_secure_option(app, secure_dir, "Live: ");
    app.add_option("--duration", o.duration_s, "Live: stop after this many seconds (0 = no limit)");
    app.add_option("--frames", o.max_frames, "Live: stop after this many frames (0 = no limit)");
    app.add_option("--on-gone", on_gone,
                   "Live: pose of a face whose writer went away: hold (last pose) or neutral")
            ->capture_default_str();
    app.add_flag("--reliable", o.reliable,
                 "Live: receive every frame (default: best effort, newest pose wins)");
    app.add_flag("--no-render", o.no_render,
                 "Live: receive and decode only (and --record-fap), no images and no GL context; "
                 "the same --stats-json, latency up to the decoded frame");
    std::string record_fap;
    app.add_option("--record-fap", record_fap,
                   "Live: record the frames of --face-id (or of the first face to arrive) as they "
                   "arrived into this .fap, at the face description's frame rate (crash-safe: "
                   "NAME.partial-PID-N.fap until the end, `fap_tool recover` after a crash)");
    std::string frame_log;
    app.add_option("--frame-log", frame_log,
                   "Live: write a CSV row per video frame (with --no-render: per decoded frame): "
                   "frame, t_s (since the start), source_frame (the frame number the first face "
                   "shows; -1 before any), latency_ms (source time -> written; empty for a "
                   "repeated frame)");
    std::string serve;
    app.add_option("--serve", serve,
                   "Live: serve the pictures over HTTP at [HOST:]PORT (HOST 127.0.0.1 unless "
                   "another IPv4 address is given; PORT 0 picks a free one): / is a page with "
                   "every face and each face alone and the live latency, /stream.mjpg the MJPEG "
                   "stream (a part a tick, header X-Source-Time: the source time in ns), "
                   "/stats.json the live statistics; with or without --out");
    app.add_option("--max-viewers", o.max_viewers,
                   "Live --serve: streams open at once, 1..256 (one more gets a 503)")
            ->capture_default_str();
    bool no_progress = false;
    app.add_flag("--no-progress", no_progress, "No progress bar (it only shows on a terminal)");
    std::string log_level = "info";
    fap::program::add_log_level_option(app, log_level);

    std::vector<std::string> args;
    for (int i = argc - 1; i > 0; --i) {
        args.emplace_back(argv[i]);  // CLI11 wants them reversed
    }
    try {
        app.parse(args);
    } catch (const CLI::CallForHelp&) {
        o.help = app.help();
        return o;
    } catch (const CLI::ParseError& e) {
        throw fap::UsageError(e.what());
    }
    o.fap_file = fap;
    o.out = out;
    o.model = model;
    o.export_model = export_model;
    o.stats_json = stats;
    o.texture = texture;
    o.texture_points = points;
    o.progress = !no_progress;
    o.log_level = fap::program::parse_log_level_option(log_level);
    parse_size(size, o);
    o.face_id = face_id;
    if (app.count("--face-id") > 0) {
        fap::program::check_face_id_option(face_id);
    }
    o.dds_config = dds_config;
    if (on_gone != "hold" && on_gone != "neutral") {
        throw fap::UsageError("--on-gone must be hold or neutral, got '" + on_gone + "'");
    }
    o.neutral_when_gone = on_gone == "neutral";
    fap::program::check_dds_options(app, o.domain, dds_config);
    fap::program::check_secure_option(app, secure_dir);
    o.secure_dir = secure_dir;
    if (!(o.duration_s >= 0) || o.max_frames < 0) {
        throw fap::UsageError("--duration and --frames must be >= 0");
    }
    o.record_fap = record_fap;
    o.frame_log = frame_log;
    const bool live_only = !o.face_id.empty() || !o.dds_config.empty() || !o.secure_dir.empty() ||
                           o.duration_s > 0 || o.max_frames > 0 || o.reliable || o.no_render ||
                           app.count("--domain") > 0 || app.count("--on-gone") > 0 ||
                           app.count("--record-fap") > 0 || app.count("--frame-log") > 0 ||
                           app.count("--serve") > 0 || app.count("--max-viewers") > 0;
    if (live_only && !o.live) {
        throw fap::UsageError(
                "--face-id, --dds-config, --secure, --domain, --duration, --frames, --on-gone, "
                "--reliable, --no-render, --record-fap, --frame-log, --serve and --max-viewers "
                "need --live");
    }
    if (app.count("--serve") > 0) {
        const ServeAddress at = parse_serve_address(serve);
        o.serve_host = at.host;
        o.serve_port = at.port;
    }
    if (app.count("--max-viewers") > 0) {
        if (o.max_viewers < 1 || o.max_viewers > 256) {
            throw fap::UsageError("--max-viewers must be in 1..256, got " +
                                  std::to_string(o.max_viewers));
        }
        if (o.serve_port < 0) {
            throw fap::UsageError("--max-viewers needs --serve");
        }
    }
    if (app.count("--record-fap") > 0 && o.record_fap.empty()) {
        throw fap::UsageError("--record-fap needs a file name, got ''");
    }
    if (app.count("--frame-log") > 0 && o.frame_log.empty()) {
        throw fap::UsageError("--frame-log needs a file name, got ''");
    }
    if (o.no_render) {
        for (const char* flag : {"--out", "--size", "--msaa", "--full-mesh", "--model", "--texture",
                                 "--texture-points", "--serve"}) {
            if (app.count(flag) > 0) {
                throw fap::UsageError(std::string(flag) +
                                      " is about images: --no-render draws none (drop one)");
            }
        }
    }
    if (app.count("--fps") > 0) {
        if (!(fps >= 1 && fps <= 240)) {
            throw fap::UsageError("--fps must be in [1, 240], got " + std::to_string(fps));
        }
        o.fps = fps;
    }
    if (o.live && app.count("--msaa") == 0) {
        o.msaa = 0;  // a live frame's latency is the viewer's: MSAA would triple the drawing
    }
    if (o.msaa != 0 && o.msaa != 2 && o.msaa != 4) {
        throw fap::UsageError("--msaa must be 0, 2 or 4, got " + std::to_string(o.msaa));
    }
    check_output_names(o);
    if (o.texture.empty() != o.texture_points.empty()) {
        throw fap::UsageError("--texture and --texture-points go together (clone mode)");
    }
    if (!o.export_model.empty() && !o.live) {
        // It writes the built-in head and exits: a flag it would ignore is a mistake to name.
        for (const char* flag : {"--fap", "--out", "--model", "--texture", "--texture-points",
                                 "--stats-json", "--size", "--fps", "--msaa", "--full-mesh"}) {
            if (app.count(flag) > 0) {
                throw fap::UsageError(std::string("--export-model writes the built-in head and "
                                                  "exits: it takes no ") +
                                      flag + " (drop one)");
            }
        }
    }
    if (o.live) {
        if (!o.fap_file.empty() || !o.export_model.empty()) {
            throw fap::UsageError("--live renders DDS frames: drop --fap / --export-model");
        }
        if (o.out.empty() && !o.no_render && o.serve_port < 0) {
            throw fap::UsageError(
                    "--out DIR|FILE.mp4|FILE.avi|- or --serve [HOST:]PORT is required with --live "
                    "(or --no-render)");
        }
    } else if (o.export_model.empty()) {
        if (o.fap_file.empty()) {
            throw fap::UsageError("--fap FILE is required (or --export-model FILE); see --help");
        }
        if (o.out.empty()) {
            throw fap::UsageError("--out DIR|FILE.mp4|FILE.avi is required with --fap");
        }
    }
    // No output may be another output or one of the inputs (it would be replaced at the end).
    run_files(o).check_names();
    return o;
}

}  // namespace player
