// SPDX-License-Identifier: MIT
// player_node's command line: parse_player_options errors, and the built binary end to end.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "fap/error.hpp"
#include "player/player_app.hpp"
#include "temp_folder.hpp"

namespace {
namespace fs = std::filesystem;

player::PlayerOptions parse(std::vector<const char*> args) {
    args.insert(args.begin(), "player_node");
    return player::parse_player_options(static_cast<int>(args.size()), args.data());
}

std::string usage_error(std::vector<const char*> args) {
    try {
        (void)parse(std::move(args));
    } catch (const fap::UsageError& e) {
        return e.what();
    }
    return "no error";
}

TEST(PlayerOptions, defaults_and_values) {
    const auto o = parse({"--fap", "a.fap", "--out", "x.mp4"});
    EXPECT_EQ(o.width, 640);
    EXPECT_EQ(o.height, 480);
    EXPECT_EQ(o.fap_file, "a.fap");
    EXPECT_FALSE(o.fps.has_value());
    EXPECT_EQ(o.msaa, 4);                                    // offline: 4x MSAA
    EXPECT_EQ(parse({"--live", "--out", "x.mp4"}).msaa, 0);  // live: edge smoothing, cheap
    EXPECT_EQ(parse({"--live", "--out", "x.mp4", "--msaa", "4"}).msaa, 4);
    const auto p = parse({"--fap", "a.fap", "--out", "d", "--size", "320x240", "--fps", "30",
                          "--msaa", "0", "--stats-json", "s.json"});
    EXPECT_EQ(p.width, 320);
    EXPECT_EQ(p.height, 240);
    EXPECT_EQ(p.fps.value_or(0), 30.0);
    EXPECT_EQ(p.msaa, 0);
    EXPECT_EQ(p.stats_json, "s.json");
    EXPECT_TRUE(parse({"--export-model", "h.glb"}).fap_file.empty());
}

TEST(PlayerOptions, live_mode_flags) {
    const auto o = parse({"--live", "--out", "d", "--face-id", "alice", "--domain", "7", "--frames",
                          "10", "--on-gone", "neutral", "--reliable"});
    EXPECT_TRUE(o.live);
    EXPECT_EQ(o.face_id, "alice");
    EXPECT_EQ(o.domain, 7);
    EXPECT_EQ(o.max_frames, 10);
    EXPECT_TRUE(o.neutral_when_gone);
    EXPECT_TRUE(o.reliable);
    EXPECT_NE(usage_error({"--live", "--out", "d", "--domain", "231"}).find("--domain"),
              std::string::npos);
    EXPECT_NE(usage_error({"--live", "--out", "d", "--on-gone", "fade"}).find("'fade'"),
              std::string::npos);
    EXPECT_NE(usage_error({"--fap", "a", "--out", "d", "--face-id", "x"}).find("--live"),
              std::string::npos);
    EXPECT_NE(usage_error({"--live", "--fap", "a", "--out", "d"}).find("--fap"), std::string::npos);
    EXPECT_NE(usage_error({"--live"}).find("--out"), std::string::npos);
}

TEST(PlayerOptions, no_render_and_record_fap_are_live_options) {
    const auto o = parse({"--live", "--no-render", "--record-fap", "got.fap", "--frames", "5"});
    EXPECT_TRUE(o.no_render);
    EXPECT_TRUE(o.out.empty());  // nothing is drawn, so no --out is needed
    EXPECT_EQ(o.record_fap, std::filesystem::path("got.fap"));
    EXPECT_EQ(parse({"--live", "--out", "d", "--record-fap", "got.fap"}).record_fap,
              std::filesystem::path("got.fap"));
    EXPECT_NE(usage_error({"--fap", "a", "--out", "d", "--no-render"}).find("--live"),
              std::string::npos);
    EXPECT_NE(usage_error({"--fap", "a", "--out", "d", "--record-fap", "g.fap"}).find("--live"),
              std::string::npos);
    EXPECT_EQ(usage_error({"--live", "--no-render", "--out", "d"}),
              "--out is about images: --no-render draws none (drop one)");
    EXPECT_NE(usage_error({"--live", "--no-render", "--size", "64x48"}).find("--size"),
              std::string::npos);
    EXPECT_EQ(usage_error({"--live", "--no-render", "--full-mesh"}),
              "--full-mesh is about images: --no-render draws none (drop one)");
    EXPECT_TRUE(parse({"--fap", "a.fap", "--out", "d", "--full-mesh"}).full_mesh);
    EXPECT_FALSE(parse({"--fap", "a.fap", "--out", "d"}).full_mesh);
    EXPECT_EQ(usage_error({"--live", "--no-render", "--record-fap", ""}),
              "--record-fap needs a file name, got ''");
    EXPECT_NE(usage_error({"--live", "--out", "d", "--record-fap", "d"}).find("--record-fap 'd'"),
              std::string::npos);
    const std::string help = parse({"--help"}).help;
    EXPECT_NE(help.find("--no-render"), std::string::npos) << help;
    EXPECT_NE(help.find("--record-fap"), std::string::npos) << help;
}

TEST(PlayerOptions, log_level_takes_the_trackers_levels) {
    EXPECT_EQ(parse({"--fap", "a", "--out", "d"}).log_level, fap::program::LogLevel::Info);
    EXPECT_EQ(parse({"--fap", "a", "--out", "d", "--log-level", "warn"}).log_level,
              fap::program::LogLevel::Warn);
    EXPECT_EQ(usage_error({"--fap", "a", "--out", "d", "--log-level", "loud"}),
              "--log-level must be error, warn, info or debug, got 'loud'");
    EXPECT_EQ(usage_error({"--live", "--out", "d", "--dds-config", ""}),
              "--dds-config needs a file name, got ''");
}

TEST(PlayerOptions, secure_is_a_live_option) {
    EXPECT_EQ(parse({"--live", "--out", "d", "--secure", "pki/player"}).secure_dir,
              std::filesystem::path("pki/player"));
    EXPECT_EQ(usage_error({"--live", "--out", "d", "--secure", ""}),
              "--secure needs a directory, got ''");
    EXPECT_NE(usage_error({"--fap", "a", "--out", "d", "--secure", "pki"}).find("--secure"),
              std::string::npos);
    const std::string help = parse({"--help"}).help;
    EXPECT_NE(help.find("--secure DIR"), std::string::npos) << help;
    EXPECT_NE(help.find("permissions.p7s"), std::string::npos) << help;
}

TEST(PlayerOptions, help_is_returned_not_printed) {
    const auto o = parse({"--help"});
    EXPECT_NE(o.help.find("--fap"), std::string::npos);
    EXPECT_NE(o.help.find("--texture-points"), std::string::npos);
    EXPECT_NE(o.help.find("--log-level"), std::string::npos);
}

TEST(PlayerOptions, errors_name_the_flag_and_value) {
    EXPECT_EQ(usage_error({"--fap", "a.fap", "--out", "d", "--size", "abc"}),
              "--size must be WxH with 16..4096, got 'abc'");
    EXPECT_NE(usage_error({"--fap", "a", "--out", "d", "--size", "8x8"}).find("'8x8'"),
              std::string::npos);
    EXPECT_NE(usage_error({"--fap", "a", "--out", "d", "--size", "640x480x2"}).find("--size"),
              std::string::npos);
    EXPECT_NE(usage_error({"--out", "d"}).find("--fap"), std::string::npos);
    EXPECT_NE(usage_error({"--fap", "a"}).find("--out"), std::string::npos);
    EXPECT_NE(usage_error({"--fap", "a", "--out", "d", "--fps", "0"}).find("--fps"),
              std::string::npos);
    EXPECT_NE(usage_error({"--fap", "a", "--out", "d", "--msaa", "3"}).find("--msaa"),
              std::string::npos);
    EXPECT_NE(usage_error({"--fap", "a", "--out", "d", "--texture", "p.png"})
                      .find("--texture-points"),
              std::string::npos);
    EXPECT_NE(usage_error({"--fap", "a", "--out", "d", "--bogus"}).find("--bogus"),
              std::string::npos);
}

// What the player would not write as asked is refused up front.
TEST(PlayerOptions, outputs_it_would_not_write_as_asked_are_usage_errors) {
    EXPECT_EQ(usage_error({"--fap", "a", "--out", "x.mkv"}),
              "--out 'x.mkv': unknown extension '.mkv', expected a directory (no extension), "
              ".mp4 or .avi");
    EXPECT_NE(usage_error({"--fap", "a", "--out", "x.gif"}).find("'.gif'"), std::string::npos);
    EXPECT_EQ(usage_error({"--export-model", "head.obj"}),
              "--export-model 'head.obj': expected a .glb or .gltf file, got '.obj'");
    EXPECT_NE(usage_error({"--fap", "a", "--out", "d", "--model", "m.obj"}).find("--model"),
              std::string::npos);
    EXPECT_EQ(usage_error({"--fap", "a", "--out", "x.mp4", "--size", "641x480"}),
              "--size 641x480: a .mp4 video needs an even width and height");
    EXPECT_EQ(usage_error({"--fap", "a", "--out", "d", "--msaa", "8"}),
              "--msaa must be 0, 2 or 4, got 8");
    // What it does write stays accepted: folders, odd sizes as PNGs, .glb/.gltf in any case.
    EXPECT_EQ(usage_error({"--fap", "a", "--out", "frames", "--size", "641x481"}), "no error");
    EXPECT_EQ(usage_error({"--fap", "a", "--out", "x.AVI"}), "no error");
    EXPECT_EQ(usage_error({"--export-model", "h.GLTF"}), "no error");
}

// --export-model writes the built-in head and exits: what it would ignore (an animation, a
// video, a photo that may not even exist) is named, not dropped with exit 0.
TEST(PlayerOptions, export_model_refuses_the_flags_it_would_ignore) {
    EXPECT_EQ(usage_error({"--export-model", "h.glb", "--fap", "a.fap"}),
              "--export-model writes the built-in head and exits: it takes no --fap (drop one)");
    EXPECT_EQ(usage_error({"--export-model", "h.glb", "--out", "x.mp4"}),
              "--export-model writes the built-in head and exits: it takes no --out (drop one)");
    EXPECT_NE(usage_error({"--export-model", "h.glb", "--texture", "missing.png",
                           "--texture-points", "missing.json"})
                      .find("it takes no --texture"),
              std::string::npos);
    for (const char* flag : {"--model", "--stats-json"}) {
        EXPECT_NE(usage_error({"--export-model", "h.glb", flag, "m.glb"}).find(flag),
                  std::string::npos)
                << flag;
    }
    EXPECT_NE(usage_error({"--export-model", "h.glb", "--size", "64x64"}).find("--size"),
              std::string::npos);
}

// An output may be neither another output nor an input: each would be replaced at the end.
TEST(PlayerOptions, an_output_on_an_input_or_on_another_output_is_a_usage_error) {
    const auto has_all = [](const std::string& msg, std::vector<std::string> parts) {
        for (const auto& p : parts) {
            if (msg.find(p) == std::string::npos) {
                return ::testing::AssertionFailure() << "'" << msg << "' lacks '" << p << "'";
            }
        }
        return ::testing::AssertionSuccess();
    };
    EXPECT_EQ(usage_error({"--fap", "j.fap", "--out", "x.mp4", "--stats-json", "j.fap"}),
              "--stats-json 'j.fap' is the --fap: an output must not overwrite an input");
    EXPECT_TRUE(has_all(usage_error({"--fap", "j.fap", "--out", "x.mp4", "--stats-json", "x.mp4"}),
                        {"--out 'x.mp4'", "--stats-json 'x.mp4'", "same file"}));
    EXPECT_TRUE(
            has_all(usage_error({"--fap", "j.fap", "--out", "x.mp4", "--stats-json", "./j.fap"}),
                    {"--stats-json './j.fap'", "the --fap 'j.fap'"}));
    const std::vector<const char*> clone{
            "--fap",      "j.fap", "--out", "d", "--texture", "photo.png", "--texture-points",
            "points.json"};
    for (const auto& [value, flag] :
         {std::pair{"photo.png", "--texture"}, std::pair{"points.json", "--texture-points"}}) {
        auto args = clone;
        args.insert(args.end(), {"--stats-json", value});
        EXPECT_TRUE(has_all(usage_error(args), {"--stats-json", value, flag}));
    }
    EXPECT_TRUE(has_all(usage_error({"--fap", "j.fap", "--out", "d", "--model", "h.glb",
                                     "--stats-json", "h.glb"}),
                        {"--stats-json 'h.glb' is the --model"}));
    EXPECT_TRUE(
            has_all(usage_error({"--live", "--out", "d", "--texture", "photo.png",
                                 "--texture-points", "points.json", "--record-fap", "photo.png"}),
                    {"--record-fap 'photo.png' is the --texture"}));
    EXPECT_TRUE(
            has_all(usage_error({"--live", "--out", "d", "--texture", "photo.png",
                                 "--texture-points", "points.json", "--frame-log", "points.json"}),
                    {"--frame-log 'points.json' is the --texture-points"}));
    EXPECT_TRUE(has_all(usage_error({"--live", "--out", "d", "--stats-json", "d/s.json"}),
                        {"--stats-json 'd/s.json'", "inside the --out folder 'd'"}));
    // Streams are no collision: both to /dev/null is fine.
    EXPECT_EQ(usage_error({"--live", "--no-render", "--stats-json", "/dev/null", "--frame-log",
                           "/dev/null"}),
              "no error");
}

struct RunResult {
    int code = -1;
    std::string output;
};

RunResult run(const std::string& args) {
    const std::string cmd = std::string(FAP_PLAYER_NODE) + " " + args + " 2>&1";
    RunResult r;
    FILE* p = popen(cmd.c_str(), "r");
    if (p == nullptr) {
        return r;
    }
    char buf[512];
    while (fgets(buf, sizeof buf, p) != nullptr) {
        r.output += buf;
    }
    const int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

class PlayerNode : public fap::testing::TempFolderTest {
protected:
    void SetUp() override { setenv("MESA_SHADER_CACHE_DISABLE", "true", 1); }
    fs::path write(const std::string& name, const std::string& text) {
        const fs::path p = dir_ / name;
        std::ofstream(p) << text;
        return p;
    }
    /// Three frames: neutral, jaw open, neutral (68-token masks, FAP 3 only).
    fs::path three_frames() {
        std::string mask(68 * 2, ' ');
        for (int i = 0; i < 68; ++i) {
            mask[static_cast<std::size_t>(2 * i)] = i == 2 ? '1' : '0';
        }
        return write("three.fap",
                     "2.1 test 25 3\n" + mask + "\n0 0\n" + mask + "\n1 300\n" + mask + "\n2 0\n");
    }
};

TEST_F(PlayerNode, bad_fap_file_exits_1_naming_file_and_line) {
    const fs::path bad = write("bad.fap", "2.1 test 25 2\n0 0 1\n");
    const auto r = run("--fap " + bad.string() + " --out " + (dir_ / "out").string());
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find("player_node: error:"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(bad.string() + ":2"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(PlayerNode, usage_error_exits_2) {
    const auto r = run("--fap x.fap --out d --size abc");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.output.find("--size must be WxH with 16..4096, got 'abc'"), std::string::npos)
            << r.output;
}

TEST_F(PlayerNode, a_face_id_with_a_space_is_a_usage_error) {
    const auto r = run("--live --out " + (dir_ / "d").string() + " --face-id 'a b'");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_EQ(r.output,
              "player_node: error: --face-id must be 1..64 printable ASCII characters without "
              "spaces, got 'a b'\n");
}

TEST_F(PlayerNode, a_frame_rate_it_cannot_play_is_refused_naming_file_and_value) {
    std::string mask(68 * 2, ' ');
    for (int i = 0; i < 68; ++i) {
        mask[static_cast<std::size_t>(2 * i)] = i == 2 ? '1' : '0';
    }
    for (const std::string fps : {"1e-300", "0", "-25", "nan", "1e300"}) {
        SCOPED_TRACE(fps);
        const fs::path f = write(
                "odd.fap", "2.1 test " + fps + " 2\n" + mask + "\n0 0\n" + mask + "\n1 300\n");
        const auto r = run("--fap " + f.string() + " --out " + (dir_ / "o.mp4").string());
        EXPECT_EQ(r.code, 1) << r.output;
        // One line naming the file, the line and the value; no internal requirement message.
        EXPECT_EQ(r.output, "player_node: error: " + f.string() +
                                    ":1: expected a frame rate in [0.1, 10000] as the header's "
                                    "fps field, found '" +
                                    fps + "'\n");
        EXPECT_FALSE(fs::exists(dir_ / "o.mp4"));
    }
}

TEST_F(PlayerNode, a_read_only_output_folder_is_named_as_such) {
    // Root writes into a read-only folder anyway: run as nobody then.
    const std::string as_a_user =
            ::geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : "";
    if (!as_a_user.empty() && !fs::exists("/usr/bin/setpriv")) {
        GTEST_SKIP() << "running as root without setpriv";
    }
    const fs::path ro = dir_ / "ro";
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write,
                    fs::perm_options::remove);
    const fs::path fap = three_frames();
    for (const char* name : {"x.mp4", "x.avi"}) {
        const fs::path out = ro / name;
        const std::string cmd = as_a_user + FAP_PLAYER_NODE + " --fap " + fap.string() + " --out " +
                                out.string() + " --size 64x48 --no-progress 2>&1";
        std::string output;
        FILE* p = popen(cmd.c_str(), "r");
        ASSERT_NE(p, nullptr);
        char buf[512];
        while (fgets(buf, sizeof buf, p) != nullptr) {
            output += buf;
        }
        const int status = pclose(p);
        EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 1) << output;
        EXPECT_EQ(output, "player_node: error: cannot write '" + out.string() + "': folder '" +
                                  ro.string() + "' is not writable (Permission denied)\n");
    }
    EXPECT_TRUE(fs::is_empty(ro));
}

TEST_F(PlayerNode, a_photo_libpng_warns_about_prints_only_the_error) {
    const fs::path photo = fs::path(FAP_SHARED_DATA) / "faces" / "astronaut.png";
    if (!fs::exists(photo)) {
        GTEST_SKIP() << photo << " missing";
    }
    // libpng says "iCCP: known incorrect sRGB profile" about this photo by itself.
    const fs::path points = write("points.json", "{}");
    const auto r = run("--fap " + three_frames().string() + " --out " + (dir_ / "o.mp4").string() +
                       " --texture " + photo.string() + " --texture-points " + points.string());
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_EQ(r.output.rfind("player_node: error: " + points.string() + ": ", 0), 0u) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

TEST_F(PlayerNode, a_bad_dds_config_is_one_line_with_cyclones_reason) {
    const fs::path xml = write("bad.xml", "<CycloneDDS><Domain><Bogus/></Domain></CycloneDDS>\n");
    const auto r = run("--live --out " + (dir_ / "d").string() + " --dds-config " + xml.string() +
                       " --duration 1");
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_EQ(r.output.rfind("player_node: error: ", 0), 0u) << r.output;
    EXPECT_NE(r.output.find(xml.string()), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("Bogus: unknown element"), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

TEST_F(PlayerNode, control_bytes_from_a_fap_file_are_printed_escaped) {
    std::string mask(68 * 2, ' ');
    for (int i = 0; i < 68; ++i) {
        mask[static_cast<std::size_t>(2 * i)] = i == 2 ? '1' : '0';
    }
    // A value line that would set the terminal's title.
    const fs::path f = write("title.fap", "2.1 test 25 1\n" + mask + "\n0 \x1b]0;owned\x07\n");
    const auto r = run("--fap " + f.string() + " --out " + (dir_ / "o.mp4").string());
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_EQ(r.output.find('\x1b'), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find('\x07'), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("'\\x1b]0;owned\\x07'"), std::string::npos) << r.output;
}

TEST_F(PlayerNode, renders_one_png_per_frame_and_stats) {
    const fs::path out = dir_ / "frames";
    const fs::path stats = dir_ / "stats.json";
    const auto r = run("--fap " + three_frames().string() + " --out " + out.string() +
                       " --size 64x48 --msaa 0 --stats-json " + stats.string());
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("player_node: info: 3 frames -> "), std::string::npos) << r.output;
    EXPECT_TRUE(fs::exists(out / "frame_00000.png"));
    EXPECT_TRUE(fs::exists(out / "frame_00002.png"));
    EXPECT_FALSE(fs::exists(out / "frame_00003.png"));
    std::ifstream in(stats);
    const auto j = nlohmann::json::parse(in);
    EXPECT_EQ(j.at("frames").get<int>(), 3);
    EXPECT_GT(j.at("render_ms_median").get<double>(), 0.0);
    EXPECT_GE(j.at("render_ms_p99").get<double>(), j.at("render_ms_median").get<double>());
}

TEST_F(PlayerNode, writes_a_video_with_the_files_frame_count) {
    const fs::path out = dir_ / "anim.avi";
    const auto r = run("--fap " + three_frames().string() + " --out " + out.string() +
                       " --size 64x48 --msaa 0 --log-level warn");
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(r.output, "") << "--log-level warn keeps the info lines out";
    cv::VideoCapture cap(out.string());
    ASSERT_TRUE(cap.isOpened());
    int n = 0;
    cv::Mat f;
    while (cap.read(f)) {
        ++n;
        EXPECT_EQ(f.cols, 64);
        EXPECT_EQ(f.rows, 48);
    }
    EXPECT_EQ(n, 3);
    // Nothing but the final file is left in the folder.
    int files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) {
        ++files;
    }
    EXPECT_EQ(files, 2);  // three.fap + anim.avi
}

TEST_F(PlayerNode, exports_the_default_head) {
    const fs::path glb = dir_ / "head.glb";
    const auto r = run("--export-model " + glb.string());
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_GT(fs::file_size(glb), 10000u);
    // ... and renders with it as --model.
    const auto again = run("--fap " + three_frames().string() + " --out " + (dir_ / "f").string() +
                           " --size 32x32 --msaa 0 --model " + glb.string());
    EXPECT_EQ(again.code, 0) << again.output;
}

// On a full disk every writer fails naming its file, exit 1, and leaves
// nothing under the final name and no temporary. RLIMIT_FSIZE stands in for the full disk (a
// write past it fails with EFBIG as one on a full disk fails with ENOSPC); SIGXFSZ is ignored
// so the write returns the error. 16 blocks: 8 KiB in dash, 16 KiB in bash.
TEST_F(PlayerNode, a_full_disk_fails_every_writer_and_leaves_nothing) {
    std::string mask(68 * 2, ' ');
    for (int i = 0; i < 68; ++i) {
        mask[static_cast<std::size_t>(2 * i)] = i == 2 ? '1' : '0';
    }
    std::string text = "2.1 test 25 40\n";
    for (int i = 0; i < 40; ++i) {
        text += mask + "\n" + std::to_string(i) + " " + std::to_string(30 * i) + "\n";
    }
    const fs::path fap = write("forty.fap", text);
    for (const std::string& args :
         {"--fap " + fap.string() + " --size 320x240 --msaa 0 --out " + (dir_ / "a.mp4").string(),
          "--fap " + fap.string() + " --size 320x240 --msaa 0 --out " + (dir_ / "a.avi").string(),
          "--fap " + fap.string() + " --size 320x240 --msaa 0 --out " + (dir_ / "f").string(),
          "--export-model " + (dir_ / "h.glb").string(),
          "--export-model " + (dir_ / "h.gltf").string()}) {
        const std::string cmd = "/bin/sh -c 'trap \"\" XFSZ; ulimit -f 16; exec \"$@\"' sh " +
                                std::string(FAP_PLAYER_NODE) + " " + args + " 2>&1";
        std::string output;
        FILE* p = popen(cmd.c_str(), "r");
        ASSERT_NE(p, nullptr);
        char buf[512];
        while (fgets(buf, sizeof buf, p) != nullptr) {
            output += buf;
        }
        const int status = pclose(p);
        EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 1) << args << "\n" << output;
        EXPECT_NE(output.find("player_node: error: cannot write '" + dir_.string()),
                  std::string::npos)
                << output;
        EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
        for (const auto& e : fs::directory_iterator(dir_)) {
            EXPECT_EQ(e.path().filename(), "forty.fap") << args << " left " << e.path();
        }
    }
}

// A PNG of w x h one-bit pixels, all black: small on disk (zeros deflate well), 3 bytes a pixel
// once decoded as a colour image.
void write_one_bit_png(const fs::path& path, std::uint32_t w, std::uint32_t h) {
    const auto be32 = [](std::string& out, std::uint32_t v) {
        for (int s = 24; s >= 0; s -= 8) {
            out += static_cast<char>((v >> s) & 0xffU);
        }
    };
    const auto chunk = [&](std::string& out, const char* type, const std::string& data) {
        be32(out, static_cast<std::uint32_t>(data.size()));
        const std::string body = std::string(type, 4) + data;
        out += body;
        be32(out, static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(body.data()),
                                                   static_cast<uInt>(body.size()))));
    };
    std::string ihdr;
    be32(ihdr, w);
    be32(ihdr, h);
    ihdr += std::string("\x01\x00\x00\x00\x00", 5);  // bit depth 1, grey, deflate, no filter/lace
    const std::string row(1 + (w + 7) / 8, '\0');
    z_stream z{};
    deflateInit(&z, 9);
    std::string idat;
    std::vector<unsigned char> buf(1 << 16);
    for (std::uint32_t y = 0; y <= h; ++y) {
        z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(row.data()));
        z.avail_in = y < h ? static_cast<uInt>(row.size()) : 0;
        do {
            z.next_out = buf.data();
            z.avail_out = static_cast<uInt>(buf.size());
            deflate(&z, y < h ? Z_NO_FLUSH : Z_FINISH);
            idat.append(reinterpret_cast<char*>(buf.data()), buf.size() - z.avail_out);
        } while (z.avail_out == 0);
    }
    deflateEnd(&z);
    std::string png = "\x89PNG\r\n\x1a\n";
    chunk(png, "IHDR", ihdr);
    chunk(png, "IDAT", idat);
    chunk(png, "IEND", "");
    std::ofstream(path, std::ios::binary) << png;
}

// A small PNG declaring 30000x30000 (2.7 GB decoded) is refused from its
// header, naming the flag, the file and the size, before anything is decoded.
TEST_F(PlayerNode, a_huge_texture_is_refused_from_its_header) {
    const fs::path png = dir_ / "huge.png";
    write_one_bit_png(png, 30000, 30000);
    ASSERT_LT(fs::file_size(png), 2'000'000U);
    const fs::path points = write("p.json", R"({"image": "huge.png", "width": 30000,
        "height": 30000, "points": {"3.5": [100, 100], "3.6": [200, 100]}})");
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = run("--fap " + three_frames().string() + " --out " + (dir_ / "o").string() +
                       " --size 64x48 --msaa 0 --texture " + png.string() + " --texture-points " +
                       points.string());
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(20));
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_EQ(r.output, "player_node: error: --texture '" + png.string() +
                                "': 30000x30000 pixels, expected at most 8192 on a side\n");
    EXPECT_FALSE(fs::exists(dir_ / "o"));
}

// A stats file that cannot be written fails the run before any frame and
// leaves no video behind (the video used to be committed before the stats failed).
TEST_F(PlayerNode, an_unwritable_stats_file_leaves_no_video) {
    fs::create_directory(dir_ / "taken");
    const auto r = run("--fap " + three_frames().string() + " --out " + (dir_ / "a.avi").string() +
                       " --size 64x48 --msaa 0 --stats-json " + (dir_ / "taken").string());
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_EQ(r.output, "player_node: error: cannot write '" + (dir_ / "taken").string() +
                                "': it is a directory; expected a file name\n");
    EXPECT_FALSE(fs::exists(dir_ / "a.avi"));
    for (const auto& e : fs::directory_iterator(dir_)) {
        EXPECT_TRUE(e.path().filename() == "three.fap" || e.path().filename() == "taken")
                << "left " << e.path();
    }
}

std::string read_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool is_char_device(const fs::path& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

// The same file under another name (a hard link, a symbolic link, "./") is still the input.
TEST_F(PlayerNode, an_output_that_is_an_input_under_another_name_is_refused) {
    const fs::path fap = three_frames();
    const std::string before = read_text(fap);
    fs::create_hard_link(fap, dir_ / "hard.fap");
    fs::create_symlink("three.fap", dir_ / "soft.fap");
    for (const fs::path& stats :
         {dir_ / "hard.fap", dir_ / "soft.fap", dir_ / "." / "three.fap", fap}) {
        const auto r = run("--fap " + fap.string() + " --out " + (dir_ / "a.avi").string() +
                           " --size 64x48 --msaa 0 --stats-json " + stats.string());
        EXPECT_EQ(r.code, 2) << r.output;
        EXPECT_NE(r.output.find("player_node: error: --stats-json '" + stats.string() +
                                "' is the --fap"),
                  std::string::npos)
                << r.output;
        EXPECT_EQ(read_text(fap), before);
        EXPECT_FALSE(fs::exists(dir_ / "a.avi"));
    }
    EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "soft.fap")));
}

// --stats-json into a character device (here through a link to /dev/null, so that a writer that
// renamed over it would replace the link, not the device) or a FIFO is written through.
TEST_F(PlayerNode, stats_into_a_device_or_a_fifo_are_written_through) {
    const fs::path fap = three_frames();
    if (is_char_device("/dev/null")) {
        fs::create_symlink("/dev/null", dir_ / "null");
        const auto r = run("--fap " + fap.string() + " --out " + (dir_ / "f").string() +
                           " --size 32x32 --msaa 0 --stats-json " + (dir_ / "null").string());
        EXPECT_EQ(r.code, 0) << r.output;
        EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "null")));
        EXPECT_TRUE(is_char_device("/dev/null"));
    }
    const fs::path fifo = dir_ / "stats.fifo";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const std::string cmd = "cat " + fifo.string() + " > " + (dir_ / "got.json").string() + " & " +
                            FAP_PLAYER_NODE + " --fap " + fap.string() + " --out " +
                            (dir_ / "g").string() + " --size 32x32 --msaa 0 --stats-json " +
                            fifo.string() + "; s=$?; wait; exit $s";
    FILE* p = popen(("/bin/sh -c '" + cmd + "' 2>&1").c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string output;
    char buf[512];
    while (fgets(buf, sizeof buf, p) != nullptr) {
        output += buf;
    }
    const int status = pclose(p);
    EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 0) << output;
    struct stat st {};
    ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the FIFO was replaced";
    std::ifstream in(dir_ / "got.json");
    EXPECT_EQ(nlohmann::json::parse(in).at("frames").get<int>(), 3);
}

// A video named like an existing folder, or in a folder it cannot write, fails before the first
// frame is drawn, saying so (it used to fail at the rename after the whole run, or as "no encoder
// could be opened"). As root every folder is writable, so that run gives root up (setpriv).
TEST_F(PlayerNode, a_video_output_it_cannot_write_fails_before_rendering) {
    const fs::path fap = three_frames();
    fs::create_directory(dir_ / "X.mp4");
    for (const char* flag : {"--out", "--stats-json"}) {
        const std::string args = std::string(flag) == "--out"
                                         ? " --out " + (dir_ / "X.mp4").string()
                                         : " --out " + (dir_ / "f").string() + " --stats-json " +
                                                   (dir_ / "X.mp4").string();
        const auto r = run("--fap " + fap.string() + " --size 64x48 --msaa 0" + args);
        EXPECT_EQ(r.code, 1) << r.output;
        EXPECT_EQ(r.output, "player_node: error: cannot write '" + (dir_ / "X.mp4").string() +
                                    "': it is a directory; expected a file name\n");
        EXPECT_FALSE(fs::exists(dir_ / "f"));
    }
    fs::create_directory(dir_ / "ro", dir_);
    fs::permissions(dir_ / "ro", fs::perms::owner_read | fs::perms::owner_exec |
                                         fs::perms::group_read | fs::perms::group_exec |
                                         fs::perms::others_read | fs::perms::others_exec);
    const std::string as =
            ::geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : "";
    const std::string cmd = as + FAP_PLAYER_NODE + " --fap " + fap.string() + " --out " +
                            (dir_ / "ro" / "a.mp4").string() + " --size 64x48 --msaa 0 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string output;
    char buf[512];
    while (fgets(buf, sizeof buf, p) != nullptr) {
        output += buf;
    }
    const int status = pclose(p);
    fs::permissions(dir_ / "ro", fs::perms::owner_all);
    EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 1) << output;
    EXPECT_EQ(output, "player_node: error: cannot write '" + (dir_ / "ro" / "a.mp4").string() +
                              "': folder '" + (dir_ / "ro").string() +
                              "' is not writable (Permission denied)\n");
}

}  // namespace
