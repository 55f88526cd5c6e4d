// SPDX-License-Identifier: MIT
// Watching a live player with real clients: tracker_node replays a .fap over loopback DDS,
// player_node --serve serves it, and ffprobe, ffmpeg, headless Chromium and 16 socket viewers
// watch; --out - pipes YUV4MPEG2 into ffprobe. Each test skips when its tool is absent
// (scripts/setup.sh installs ffmpeg and chromium-headless-shell).
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <latch>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>
#include <vector>

#include "dds_domain.hpp"
#include "fap/fap_file.hpp"
#include "live_test_util.hpp"
#include "mjpeg_client.hpp"
#include "run_command.hpp"

namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;
using namespace fapcast_test;
using fap::testing::HttpStream;
using fap::testing::run_command;

bool have(const std::string& tool) {
    return run_command("command -v " + tool + " >/dev/null").status == 0;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

class LiveView : public ::testing::Test {
protected:
    void SetUp() override {
        unsetenv("CYCLONEDDS_URI");  // both sides use the built-in loopback-only config
        dir_ = fs::temp_directory_path() / ("fapcast_live_view_" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        // Two seconds of a talking, turning head: the jaw and the head yaw on sines.
        fap::FapAnimation anim;
        for (int i = 0; i < 50; ++i) {
            fap::FapFrame f;
            f.frame_number = static_cast<std::uint32_t>(i);
            const double t = 2 * M_PI * i / 50.0;
            f.set(3, static_cast<int>(600 + 500 * std::sin(2 * t)));
            f.set(49, static_cast<int>(25000 * std::sin(t)));
            anim.frames.push_back(f);
        }
        fap_ = dir_ / "talk.fap";
        fap::write_fap_file(fap_, anim);
    }
    void TearDown() override {
        for (const pid_t pid : {player_, tracker_}) {
            if (pid > 0) {
                ::kill(pid, SIGKILL);
                (void)wait_exit(pid);
            }
        }
        fs::remove_all(dir_);
    }
    static std::string domain() { return fap::testing::test_domain_arg(); }
    std::string face() const { return "view-" + std::to_string(::getpid()); }

    // player_node --live --serve on any free port, then the replay; returns the port.
    int start(const std::vector<std::string>& extra, double duration_s = 20) {
        std::vector<std::string> argv{FAP_PLAYER_NODE, "--live",
                                      "--serve",       "127.0.0.1:0",
                                      "--face-id",     face(),
                                      "--domain",      domain(),
                                      "--duration",    std::to_string(duration_s),
                                      "--stats-json",  (dir_ / "player.json").string()};
        argv.insert(argv.end(), extra.begin(), extra.end());
        player_ = spawn(argv, player_log());
        const auto up = wait_for_text(player_log(), "live on", 20s);
        EXPECT_TRUE(up) << slurp(player_log());
        // The port in "serving on http://127.0.0.1:PORT/" (no std::regex: GCC 12 warns inside it
        // under the sanitizers' -O3).
        const std::string log = slurp(player_log());
        const std::string prefix = "serving on http://127.0.0.1:";
        const std::size_t at = log.find(prefix);
        int port = 0;
        if (at != std::string::npos) {
            std::size_t end = at + prefix.size();
            while (end < log.size() && std::isdigit(static_cast<unsigned char>(log[end])) != 0) {
                ++end;
            }
            if (end > at + prefix.size() && end < log.size() && log[end] == '/') {
                port = std::stoi(log.substr(at + prefix.size(), end - at - prefix.size()));
            }
        }
        if (!up || port == 0) {
            ADD_FAILURE() << "no URL in the player's log: " << log;
            return 0;
        }
        tracker_ = spawn({FAP_TRACKER_NODE, "--input", fap_.string(), "--publish", "--loop",
                          "--face-id", face(), "--domain", domain(), "--wait-readers", "1"},
                         dir_ / "tracker.log");
        EXPECT_TRUE(wait_for_text(player_log(), "' is live", 15s)) << slurp(player_log());
        return port;
    }
    // Stops the replay and the player (SIGINT: it commits its stats); the player's stats.
    nlohmann::json stop() {
        ::kill(tracker_, SIGINT);
        (void)wait_exit(tracker_);
        tracker_ = -1;
        ::kill(player_, SIGINT);
        const int status = wait_exit(player_);
        player_ = -1;
        EXPECT_EQ(status, 0) << slurp(player_log());
        return nlohmann::json::parse(slurp(dir_ / "player.json"));
    }
    fs::path player_log() const { return dir_ / "player.log"; }

    fs::path dir_;
    fs::path fap_;
    pid_t player_ = -1;
    pid_t tracker_ = -1;
};

TEST_F(LiveView, ffprobe_reads_mjpeg_at_the_players_size_and_ffmpeg_50_frames_in_real_time) {
    if (!have("ffprobe") || !have("ffmpeg")) {
        GTEST_SKIP() << "no ffprobe/ffmpeg (scripts/setup.sh installs ffmpeg)";
    }
    // With a video beside it: --serve works with or without --out.
    const fs::path video = dir_ / "beside.mp4";
    const int port = start({"--size", "320x240", "--msaa", "0", "--out", video.string()});
    ASSERT_GT(port, 0);
    const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/stream.mjpg";
    const auto probe = run_command(
            "timeout 20 ffprobe -v error -show_entries "
            "stream=codec_name,width,height -of compact " +
            url);
    EXPECT_EQ(probe.status, 0) << probe.output;
    EXPECT_NE(probe.output.find("stream|codec_name=mjpeg|width=320|height=240"), std::string::npos)
            << probe.output;
    const auto t0 = std::chrono::steady_clock::now();
    const auto read = run_command("timeout 20 ffmpeg -nostdin -v error -i " + url +
                                  " -frames:v 50 -f null -");
    const double took = seconds_since(t0);
    EXPECT_EQ(read.status, 0) << read.output;
    EXPECT_LE(took, 50 / 25.0 + 1.0) << "50 frames took " << took << " s";
    RecordProperty("ffmpeg_50_frames_s", std::to_string(took));
    const auto stats = stop();
    EXPECT_GE(stats.at("serve").at("viewers_total").get<int>(), 2);
    const auto frames = run_command(
            "ffprobe -v error -count_frames -show_entries "
            "stream=nb_read_frames -of csv=p=0 " +
            video.string());
    EXPECT_EQ(std::atoi(frames.output.c_str()), stats.at("frames").get<int>()) << frames.output;
}

TEST_F(LiveView, headless_chromium_shows_the_avatar_and_two_screenshots_1_s_apart_differ) {
    const std::string chromium = have("chromium-headless-shell") ? "chromium-headless-shell"
                                 : have("chromium")              ? "chromium --headless"
                                                                 : "";
    if (chromium.empty()) {
        GTEST_SKIP() << "no chromium-headless-shell (scripts/setup.sh installs it)";
    }
    const int port = start({"--size", "320x240", "--msaa", "0"});
    ASSERT_GT(port, 0);
    const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/";
    std::vector<cv::Mat> shots;
    for (const char* name : {"shot_a.png", "shot_b.png"}) {
        if (!shots.empty()) {
            std::this_thread::sleep_for(1s);
        }
        const fs::path png = dir_ / name;
        const auto r =
                run_command("timeout 60 " + chromium +
                            " --no-sandbox --disable-gpu --hide-scrollbars --no-first-run "
                            "--user-data-dir=" +
                            (dir_ / "chromium").string() +
                            " --window-size=400,420 --screenshot=" + png.string() + " " + url);
        ASSERT_TRUE(fs::exists(png)) << r.output;
        shots.push_back(cv::imread(png.string(), cv::IMREAD_COLOR));
        if (const char* keep = std::getenv("FAP_KEEP_SCREENSHOTS")) {
            fs::copy_file(png, fs::path(keep) / name, fs::copy_options::overwrite_existing);
        }
    }
    // The player's picture on the page: its background colour, 41 46 56 (RGB), around the head.
    cv::Mat masks[2];
    cv::Rect boxes[2];
    for (int k = 0; k < 2; ++k) {
        ASSERT_FALSE(shots[k].empty());
        cv::inRange(shots[k], cv::Scalar(50, 40, 35), cv::Scalar(62, 52, 47), masks[k]);
        boxes[k] = cv::boundingRect(masks[k]);
        EXPECT_GE(boxes[k].width, 300) << "no 320x240 picture on the page (shot " << k << ")";
        EXPECT_GE(boxes[k].height, 220) << "shot " << k;
        // Inside it, the head: a good share of pixels that are not the background.
        const cv::Rect in = boxes[k] & cv::Rect(0, 0, shots[k].cols, shots[k].rows);
        const double head = 1.0 - cv::countNonZero(masks[k](in)) / static_cast<double>(in.area());
        EXPECT_GT(head, 0.10) << "the picture holds no avatar (shot " << k << ")";
        RecordProperty("head_share_" + std::to_string(k), std::to_string(head));
    }
    const cv::Rect grid = boxes[0] & boxes[1];
    cv::Mat diff;
    cv::absdiff(shots[0](grid), shots[1](grid), diff);
    cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
    const int changed = cv::countNonZero(diff > 24);
    EXPECT_GT(changed, 500) << "the two screenshots show the same picture";
    RecordProperty("pixels_changed", changed);
    (void)stop();
}

TEST_F(LiveView, y4m_on_stdout_holds_exactly_the_frames_the_player_reports) {
    if (!have("ffprobe")) {
        GTEST_SKIP() << "no ffprobe (scripts/setup.sh installs ffmpeg)";
    }
    const std::string probe =
            " | ffprobe -v error -count_frames -show_entries "
            "stream=codec_name,width,height,nb_read_frames -of compact -i - ; "
            "echo \"player=${PIPESTATUS[0]}\"";
    // Live (a replay on the wire), and offline.
    const pid_t tracker = spawn({FAP_TRACKER_NODE, "--input", fap_.string(), "--publish", "--loop",
                                 "--face-id", face(), "--domain", domain()},
                                dir_ / "tracker.log");
    tracker_ = tracker;
    const auto live = run_command("bash -c '" + std::string(FAP_PLAYER_NODE) +
                                  " --live --face-id " + face() + " --domain " + domain() +
                                  " --frames 40 --fps 25 --size 160x120 --msaa 0 --out - "
                                  "--stats-json " +
                                  (dir_ / "live.json").string() + " 2>" +
                                  (dir_ / "live.log").string() + probe + "'");
    const int frames = nlohmann::json::parse(slurp(dir_ / "live.json")).at("frames").get<int>();
    EXPECT_EQ(frames, 40);
    EXPECT_NE(live.output.find("stream|codec_name=rawvideo|width=160|height=120|nb_read_frames=" +
                               std::to_string(frames)),
              std::string::npos)
            << live.output << slurp(dir_ / "live.log");
    EXPECT_NE(live.output.find("player=0"), std::string::npos) << slurp(dir_ / "live.log");
    EXPECT_NE(slurp(dir_ / "live.log").find("live on"), std::string::npos);  // the log: stderr

    const auto offline = run_command("bash -c '" + std::string(FAP_PLAYER_NODE) + " --fap " +
                                     fap_.string() + " --size 160x120 --msaa 0 --out - 2>" +
                                     (dir_ / "offline.log").string() + probe + "'");
    EXPECT_NE(offline.output.find("width=160|height=120|nb_read_frames=50"), std::string::npos)
            << offline.output << slurp(dir_ / "offline.log");
    EXPECT_NE(offline.output.find("player=0"), std::string::npos) << slurp(dir_ / "offline.log");

    // A reader that leaves ends a live run (not 10 s later, not by SIGPIPE): the stats are written.
    const auto t0 = std::chrono::steady_clock::now();
    const auto gone = run_command(
            "bash -c '" + std::string(FAP_PLAYER_NODE) + " --live --face-id nobody --domain " +
            domain() + " --duration 10 --size 160x120 --msaa 0 --out - --stats-json " +
            (dir_ / "gone.json").string() + " 2>" + (dir_ / "gone.log").string() +
            " | head -c 100000 >/dev/null; echo \"player=${PIPESTATUS[0]}\"'");
    EXPECT_LT(seconds_since(t0), 8.0);
    EXPECT_NE(gone.output.find("player=3"), std::string::npos)  // nothing arrived: exit 3
            << gone.output << slurp(dir_ / "gone.log");
    EXPECT_NE(slurp(dir_ / "gone.log").find("standard output was closed by its reader"),
              std::string::npos)
            << slurp(dir_ / "gone.log");
    EXPECT_GT(nlohmann::json::parse(slurp(dir_ / "gone.json")).at("frames").get<int>(), 0);
}

TEST_F(LiveView, sixteen_viewers_get_95_percent_of_the_frames_and_a_stalled_one_stalls_nobody) {
    const int port = start({"--fps", "25", "--msaa", "0", "--max-viewers", "20"});
    ASSERT_GT(port, 0);
    // One viewer that reads its headers and then nothing, with a small socket buffer.
    HttpStream stalled(port, "/stream.mjpg", 4096);
    ASSERT_EQ(stalled.response(5s).first, 200);
    constexpr int kViewers = 16;
    constexpr double kSeconds = 4;
    struct Count {
        std::atomic<int> parts{0};
        std::atomic<long long> first{-1}, last{-1};
        std::atomic<bool> ok{false};
    };
    std::vector<Count> counts(kViewers);
    // They count together, once all are in (cpp-httplib's listen backlog is 5: a viewer whose
    // connection came in a crowd may wait for the kernel's SYN retry, 1 s).
    std::latch all_in(kViewers);
    std::vector<std::thread> viewers;
    for (int v = 0; v < kViewers; ++v) {
        viewers.emplace_back([&, v] {
            HttpStream http(port, "/stream.mjpg");
            const bool in = http.response(5s).first == 200 && http.next_part(5s);
            all_in.arrive_and_wait();
            if (!in) {
                return;
            }
            (void)http.next_part(5s);  // what came while the others connected: the newest part
            const auto t0 = std::chrono::steady_clock::now();
            while (seconds_since(t0) < kSeconds) {
                const auto p = http.next_part(2s);
                if (!p || p->headers.count("x-source-time") == 0) {
                    return;
                }
                const long long seq = std::stoll(p->headers.at("x-part"));
                if (counts[v].first < 0) {
                    counts[v].first = seq;
                }
                counts[v].last = seq;
                ++counts[v].parts;
            }
            counts[v].ok = true;
        });
    }
    for (auto& t : viewers) {
        t.join();
    }
    for (int v = 0; v < kViewers; ++v) {
        EXPECT_TRUE(counts[v].ok) << "viewer " << v << " lost its stream";
        const long long published = counts[v].last - counts[v].first + 1;
        EXPECT_GE(counts[v].parts, 0.95 * static_cast<double>(published))
                << "viewer " << v << " of " << published;
        EXPECT_GE(counts[v].parts, 0.95 * 25 * kSeconds - 2) << "viewer " << v;
    }
    const auto stats = stop();
    const auto& serve = stats.at("serve");
    EXPECT_GE(serve.at("viewers_peak").get<int>(), kViewers);  // (the stalled one may be gone)
    RecordProperty("served_p50_ms",
                   std::to_string(serve.at("served_latency_ms").at("median").get<double>()));
    RecordProperty("served_p99_ms",
                   std::to_string(serve.at("served_latency_ms").at("p99").get<double>()));
    RecordProperty("pixel_p99_ms", std::to_string(stats.at("latency_ms").at("p99").get<double>()));
}

TEST_F(LiveView, a_port_in_use_is_one_error_line_before_anything_runs) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    ASSERT_EQ(::listen(fd, 1), 0);
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    const std::string port = std::to_string(ntohs(a.sin_port));
    const auto t0 = std::chrono::steady_clock::now();
    const auto r =
            run_command(std::string(FAP_PLAYER_NODE) + " --live --face-id x --domain " + domain() +
                        " --serve 127.0.0.1:" + port + " --out " + (dir_ / "never.mp4").string());
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_EQ(r.output, "player_node: error: --serve 127.0.0.1:" + port +
                                ": cannot listen there (the port is in use)\n");
    EXPECT_LT(seconds_since(t0), 1.0) << "the renderer or DDS started first";
    EXPECT_FALSE(fs::exists(dir_ / "never.mp4"));
    ::close(fd);
    // And the flag's own mistakes are usage errors.
    const auto bad = run_command(std::string(FAP_PLAYER_NODE) + " --live --serve 127.0.0.1:http");
    EXPECT_EQ(bad.status, 2) << bad.output;
    EXPECT_EQ(bad.output.rfind("player_node: error: --serve must be PORT, :PORT or HOST:PORT", 0),
              0U)
            << bad.output;
    const auto offline = run_command(std::string(FAP_PLAYER_NODE) + " --fap " + fap_.string() +
                                     " --out " + (dir_ / "x.mp4").string() + " --serve 8090");
    EXPECT_EQ(offline.status, 2) << offline.output;
    EXPECT_NE(offline.output.find("need --live"), std::string::npos) << offline.output;
    const auto none =
            run_command(std::string(FAP_PLAYER_NODE) + " --live --serve 0 --max-viewers 0");
    EXPECT_EQ(none.status, 2) << none.output;
    EXPECT_EQ(none.output, "player_node: error: --max-viewers must be in 1..256, got 0\n");
    const auto blind = run_command(std::string(FAP_PLAYER_NODE) + " --live --no-render --serve 0");
    EXPECT_EQ(blind.status, 2) << blind.output;
    EXPECT_EQ(blind.output,
              "player_node: error: --serve is about images: --no-render draws none (drop one)\n");
    const auto odd = run_command(std::string(FAP_PLAYER_NODE) + " --live --out - --size 161x120");
    EXPECT_EQ(odd.status, 2) << odd.output;
    EXPECT_EQ(odd.output,
              "player_node: error: --size 161x120: --out - (YUV4MPEG2, 4:2:0) needs an even "
              "width and height\n");
}

}  // namespace
