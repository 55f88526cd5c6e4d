// SPDX-License-Identifier: MIT
// player_node's command line: parse_player_options errors, and the built binary end to end.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "fap/error.hpp"
#include "player/player_app.hpp"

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

TEST(PlayerOptions, log_level_takes_the_trackers_levels) {
    EXPECT_EQ(parse({"--fap", "a", "--out", "d"}).log_level, fap::node::LogLevel::Info);
    EXPECT_EQ(parse({"--fap", "a", "--out", "d", "--log-level", "warn"}).log_level,
              fap::node::LogLevel::Warn);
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

class PlayerNode : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("fapcast_player_cli_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        setenv("MESA_SHADER_CACHE_DISABLE", "true", 1);
    }
    void TearDown() override { fs::remove_all(dir_); }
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
    fs::path dir_;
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

}  // namespace
