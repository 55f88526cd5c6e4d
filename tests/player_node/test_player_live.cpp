// SPDX-License-Identifier: MIT
// player_node --live end to end: a FapWriter in this process, player_node subscribing on loopback;
// and run_player's live loop in this process, drawing through NullRenderers.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dds_domain.hpp"
#include "fap/fap_file.hpp"
#include "fap/program/log.hpp"
#include "fap/transport/fap_stream.hpp"
#include "fap/transport/participant.hpp"
#include "live_test_util.hpp"
#include "player/null_renderer.hpp"
#include "player/player_app.hpp"

namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;
using namespace fapcast_test;

class PlayerLive : public ::testing::Test {
protected:
    void SetUp() override {
        setenv("MESA_SHADER_CACHE_DISABLE", "true", 1);
        unsetenv("CYCLONEDDS_URI");  // both sides use the built-in loopback-only config
        dir_ = fs::temp_directory_path() / ("fapcast_player_live_" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    fs::path dir_;
};

TEST_F(PlayerLive, renders_a_published_face_then_holds_it_when_the_writer_goes) {
    const std::string face = "render-live-" + std::to_string(::getpid());
    const fs::path out = dir_ / "frames";
    const fs::path stats = dir_ / "stats.json";
    const std::string cmd = std::string(FAP_PLAYER_NODE) + " --live --face-id " + face +
                            " --frames 60 --fps 20 --size 64x48 --msaa 0 --out " + out.string() +
                            " --stats-json " + stats.string() + " > " +
                            (dir_ / "log.txt").string() + " 2>&1";
    std::atomic<int> status{-1};
    std::thread player([&] { status = std::system(cmd.c_str()); });

    {
        fap::transport::Participant participant;
        fap::transport::FapWriter writer(participant, face);
        ASSERT_TRUE(writer.wait_for_readers(1, 20s)) << "player_node never subscribed";
        fap::FapFrame open;
        open.set(3, 500);
        open.set(5, -400);
        open.set(4, -200);
        // Another test's reader on domain 0 may have satisfied wait_for_readers: publish until
        // player_node has the face, then ~1 s more of the open mouth.
        int after_live = 0;
        for (int i = 0; i < 400 && after_live < 20; ++i) {
            open.frame_number = static_cast<std::uint32_t>(i);
            (void)writer.publish(open);
            std::this_thread::sleep_for(50ms);
            std::ifstream log_so_far(dir_ / "log.txt");
            const std::string text((std::istreambuf_iterator<char>(log_so_far)), {});
            after_live += text.find("' is live") != std::string::npos ? 1 : 0;
        }
    }  // the writer goes away; player_node holds the last pose
    player.join();
    ASSERT_TRUE(WIFEXITED(status.load()) && WEXITSTATUS(status.load()) == 0)
            << std::ifstream(dir_ / "log.txt").rdbuf();
    std::ifstream in(stats);
    EXPECT_EQ(nlohmann::json::parse(in).at("frames").get<int>(), 60);
    std::ifstream log_in(dir_ / "log.txt");
    const std::string log((std::istreambuf_iterator<char>(log_in)), {});
    EXPECT_NE(log.find("went away"), std::string::npos) << log;
    // The first frame (before any sample) is neutral; the last holds the open mouth: they differ.
    const cv::Mat first = cv::imread((out / "frame_00000.png").string());
    const cv::Mat last = cv::imread((out / "frame_00059.png").string());
    ASSERT_FALSE(first.empty());
    ASSERT_FALSE(last.empty());
    cv::Mat diff;
    cv::absdiff(first, last, diff);
    EXPECT_GT(cv::sum(diff)[2], 2000.0) << "the open mouth never reached the picture";
}

TEST_F(PlayerLive, a_player_slower_than_its_fps_keeps_the_video_on_the_wall_clock) {
    // 640x480 with 4x MSAA plus a PNG per frame is slower than 100 frames/s on a CPU renderer:
    // the ticks missed while drawing repeat the last image, so the output still holds one frame
    // per tick of --fps and lasts as long as the run (it stays in sync with the sender).
    const fs::path out = dir_ / "slow";
    const fs::path stats = dir_ / "slow.json";
    const std::string cmd = std::string(FAP_PLAYER_NODE) +
                            " --live --face-id nobody --duration 2 --fps 100 --size 640x480"
                            " --msaa 4 --out " +
                            out.string() + " --stats-json " + stats.string() + " > " +
                            (dir_ / "slow.log").string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << status;
    ASSERT_EQ(WEXITSTATUS(status), player::kExitNothingArrived) << slurp(dir_ / "slow.log");
    std::ifstream in(stats);
    const auto j = nlohmann::json::parse(in);
    const int frames = j.at("frames").get<int>();
    const int repeated = j.at("frames_repeated").get<int>();
    EXPECT_GE(frames, 180) << repeated << " repeated";
    EXPECT_LE(frames, 202) << repeated << " repeated";
    std::size_t pngs = 0;
    for (const auto& e : fs::directory_iterator(out)) {
        pngs += e.path().extension() == ".png" ? 1U : 0U;
    }
    EXPECT_EQ(pngs, static_cast<std::size_t>(frames));
    RecordProperty("frames_repeated", repeated);
}

TEST_F(PlayerLive, a_player_that_receives_nothing_warns_says_so_and_records_no_fap) {
    // Nobody publishes this face: a warning, stats that say "nothing" (null latency over 0
    // samples, not 0 ms), the documented exit status, and no 0-frame .fap (which player_node
    // --fap refuses: PlayerLoop.a_fap_without_frames_makes_no_renderer_and_no_output).
    const fs::path stats = dir_ / "nothing.json";
    const fs::path record = dir_ / "nothing.fap";
    const fs::path frame_log = dir_ / "nothing.csv";
    const fs::path log = dir_ / "nothing.log";
    for (const bool render : {false, true}) {
        std::vector<std::string> argv{FAP_PLAYER_NODE, "--live",
                                      "--face-id",     "nobody-" + std::to_string(::getpid()),
                                      "--domain",      fap::testing::test_domain_arg(),
                                      "--duration",    "1.5",
                                      "--record-fap",  record.string(),
                                      "--frame-log",   frame_log.string(),
                                      "--stats-json",  stats.string()};
        if (render) {
            argv.insert(argv.end(), {"--out", (dir_ / "nothing_frames").string(), "--size", "64x48",
                                     "--msaa", "0", "--fps", "10"});
        } else {
            argv.emplace_back("--no-render");
        }
        EXPECT_EQ(wait_exit(spawn(argv, log)), player::kExitNothingArrived) << slurp(log);
        const std::string text = slurp(log);
        EXPECT_NE(text.find("nothing arrived: no frame of face 'nobody-"), std::string::npos)
                << text;
        EXPECT_NE(text.find("--record-fap '" + record.string() + "': no frame to record"),
                  std::string::npos)
                << text;
        EXPECT_FALSE(fs::exists(record));
        for (const auto& e : fs::directory_iterator(dir_)) {
            EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos)
                    << e.path();
        }
        std::ifstream in(stats);
        const auto j = nlohmann::json::parse(in);
        EXPECT_TRUE(j.at("latency_ms").at("median").is_null()) << j.dump();
        EXPECT_TRUE(j.at("latency_ms").at("p99").is_null()) << j.dump();
        EXPECT_EQ(j.at("latency_ms").at("count"), 0) << j.dump();
        EXPECT_EQ(j.at("frames_decoded"), 0) << j.dump();
        EXPECT_EQ(j.at("nothing_arrived"), true) << j.dump();
    }
    // The exit status is documented where the user looks.
    const fs::path help = dir_ / "help.txt";
    EXPECT_EQ(wait_exit(spawn({FAP_PLAYER_NODE, "--help"}, help)), 0);
    EXPECT_NE(slurp(help).find(std::to_string(player::kExitNothingArrived) +
                               " --live: nothing arrived"),
              std::string::npos)
            << slurp(help);
}

TEST_F(PlayerLive, the_grid_of_tiles_follows_the_faces_that_publish) {
    // No face yet: one tile of the full size. Two faces publishing: a 2x1 grid of half-width
    // tiles, kept when their writers go (the tiles hold the last poses). A domain of its own
    // keeps the faces of other tests out of the grid; both sides use the loopback config file.
    const std::uint32_t domain = fap::testing::hold_new_domain();
    const fs::path config = fs::path(FAP_TEST_DATA) / "cyclonedds_loopback.xml";
    player::PlayerOptions o;
    o.live = true;
    o.domain = static_cast<int>(domain);
    o.dds_config = config;
    o.out = dir_ / "grid";
    o.width = 64;
    o.height = 48;
    o.msaa = 0;
    o.fps = 20.0;
    o.max_frames = 60;  // 3 s: discovery, 0.8 s of frames, the writers leaving
    o.progress = false;
    std::mutex mutex;
    std::vector<std::array<int, 3>> made;  // width, height, msaa of each renderer
    std::ostringstream out;
    const fap::program::Log log("player_node", fap::program::LogLevel::Info, out);
    player::RenderStats stats;
    std::exception_ptr failure;
    std::thread loop([&] {
        try {
            stats = player::run_player(o, log, [&](int w, int h, int msaa) {
                const std::lock_guard lock(mutex);
                made.push_back({w, h, msaa});
                return std::make_unique<player::NullRenderer>(w, h, msaa);
            });
        } catch (...) {
            failure = std::current_exception();
        }
    });
    const auto renderers_made = [&] {
        const std::lock_guard lock(mutex);
        return made.size();
    };
    // Writers in this process match at once: start them after the first (faceless) tile.
    for (int i = 0; i < 2000 && renderers_made() == 0; ++i) {
        std::this_thread::sleep_for(10ms);
    }
    {
        fap::transport::Participant participant(domain, config);
        fap::transport::FapWriter alice(participant, "grid-alice");
        fap::transport::FapWriter bob(participant, "grid-bob");
        EXPECT_TRUE(alice.wait_for_readers(1, 20s) && bob.wait_for_readers(1, 20s))
                << "the live loop never subscribed";
        fap::FapFrame open;
        open.set(3, 500);
        for (int i = 0; i < 16; ++i) {  // ~0.8 s of both faces
            open.frame_number = static_cast<std::uint32_t>(i);
            (void)alice.publish(open);
            (void)bob.publish(open);
            std::this_thread::sleep_for(50ms);
        }
    }
    loop.join();
    ASSERT_FALSE(failure) << out.str();
    EXPECT_EQ(stats.frames, 60);
    ASSERT_GE(made.size(), 2u) << out.str();
    EXPECT_EQ(made.front(), (std::array<int, 3>{64, 48, 0}));
    EXPECT_EQ(made.back(), (std::array<int, 3>{32, 48, 0}));
    EXPECT_NE(out.str().find("face 'grid-alice' is live"), std::string::npos) << out.str();
    EXPECT_NE(out.str().find("face 'grid-bob' went away"), std::string::npos) << out.str();
    std::size_t pngs = 0;
    for (const auto& e : fs::directory_iterator(o.out)) {
        pngs += e.path().extension() == ".png" ? 1U : 0U;
    }
    EXPECT_EQ(pngs, 60U);
}

// --- Faults: a publisher killed, a player killed and restarted, a flood ---

// A domain no other test process uses, so that another test's reader neither satisfies
// wait_for_readers nor shares the flood.
using fap::testing::test_domain;
using fap::testing::test_domain_arg;

double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) {
    cv::Mat d;
    cv::absdiff(a, b, d);
    const cv::Scalar s = cv::mean(d);
    return (s[0] + s[1] + s[2]) / 3.0;
}

// Renders `frame` offline at the live tests' size: what the face must look like.
cv::Mat render_offline(const fs::path& dir, const fap::FapFrame& frame) {
    fap::FapAnimation anim;
    anim.frames.push_back(frame);
    anim.frames.back().frame_number = 0;
    fap::write_fap_file(dir / "ref.fap", anim);
    const std::string cmd = std::string(FAP_PLAYER_NODE) + " --fap " + (dir / "ref.fap").string() +
                            " --out " + (dir / "ref").string() +
                            " --size 64x48 --msaa 0 --log-level error";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
    cv::Mat img = cv::imread((dir / "ref" / "frame_00000.png").string());
    fs::remove_all(dir / "ref");
    return img;
}

std::vector<std::string> live_player(const std::string& face, const fs::path& out,
                                     std::vector<std::string> more) {
    std::vector<std::string> argv{FAP_PLAYER_NODE,   "--live", "--face-id", face,        "--domain",
                                  test_domain_arg(), "--fps",  "20",        "--size",    "64x48",
                                  "--msaa",          "0",      "--out",     out.string()};
    argv.insert(argv.end(), more.begin(), more.end());
    return argv;
}

TEST_F(PlayerLive, a_publisher_killed_mid_stream_turns_the_face_neutral_within_1s) {
    const std::string face = "killed-" + std::to_string(::getpid());
    const fs::path out = dir_ / "killed";
    const fs::path log = dir_ / "player.log";
    const pid_t player = spawn(live_player(face, out,
                                           {"--duration", "4", "--on-gone", "neutral",
                                            "--stats-json", (dir_ / "s.json").string()}),
                               log);
    const pid_t publisher =
            spawn({FAP_TRANSPORT_PEER, "publish", "--domain", test_domain_arg(), "--face", face,
                   "--frames", "0", "--period-ms", "40", "--wait-readers", "1"},
                  dir_ / "publisher.log");
    ASSERT_TRUE(wait_for_text(log, "face '" + face + "' is live", 10s)) << slurp(log);
    std::this_thread::sleep_for(500ms);
    ::kill(publisher, SIGKILL);
    (void)wait_exit(publisher);
    const auto gone = wait_for_text(log, "face '" + face + "' went away (neutral)", 3s);
    ASSERT_TRUE(gone) << slurp(log);
    EXPECT_LE(gone->count(), 1000) << "a killed tracker must be noticed within 1 s";
    RecordProperty("gone_after_kill_ms", static_cast<int>(gone->count()));
    ASSERT_EQ(wait_exit(player), 0) << slurp(log);
    // The last frame is the neutral face again, exactly.
    const std::size_t frames = nlohmann::json::parse(slurp(dir_ / "s.json")).at("frames");
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05zu.png", frames - 1);
    const cv::Mat last = cv::imread((out / name).string());
    ASSERT_FALSE(last.empty());
    EXPECT_EQ(mean_abs_diff(last, render_offline(dir_, fap::FapFrame{})), 0.0);
}

TEST_F(PlayerLive, a_player_killed_and_restarted_gets_the_face_at_once) {
    const std::string face = "restart-" + std::to_string(::getpid());
    std::atomic<bool> stop{false};
    fap::FapFrame open;
    open.set(3, 500);
    open.set(5, -400);
    fap::transport::Participant participant(test_domain());
    fap::transport::FapWriter writer(participant, face);
    std::thread publisher([&] {
        for (std::uint32_t i = 0; !stop; ++i) {
            open.frame_number = i;
            (void)writer.publish(open);
            std::this_thread::sleep_for(40ms);
        }
    });
    const pid_t first = spawn(live_player(face, dir_ / "first", {}), dir_ / "first.log");
    const bool first_live = wait_for_text(dir_ / "first.log", "is live", 10s).has_value();
    ::kill(first, SIGKILL);
    (void)wait_exit(first);
    const pid_t second = spawn(live_player(face, dir_ / "second",
                                           {"--frames", "20", "--reliable", "--stats-json",
                                            (dir_ / "s.json").string()}),
                               dir_ / "second.log");
    const auto live = wait_for_text(dir_ / "second.log", "is live", 10s);
    const int rc = wait_exit(second);
    stop = true;
    publisher.join();
    ASSERT_TRUE(first_live) << slurp(dir_ / "first.log");
    ASSERT_TRUE(live) << slurp(dir_ / "second.log");
    ASSERT_EQ(rc, 0) << slurp(dir_ / "second.log");
    EXPECT_LE(live->count(), 2000) << "from start to the face, start-up included";
    RecordProperty("restart_to_face_ms", static_cast<int>(live->count()));
    const auto stats = nlohmann::json::parse(slurp(dir_ / "s.json"));
    EXPECT_GT(stats.at("samples_received").get<int>(), 0);
    // Its last frame (1 s in) shows the open mouth the writer sends.
    const cv::Mat last = cv::imread((dir_ / "second" / "frame_00019.png").string());
    ASSERT_FALSE(last.empty());
    fap::FapFrame want = open;
    EXPECT_LT(mean_abs_diff(last, render_offline(dir_, want)), 0.5);
    EXPECT_GT(mean_abs_diff(last, render_offline(dir_, fap::FapFrame{})), 0.5);
}

TEST_F(PlayerLive, a_flood_of_out_of_range_values_is_clamped_counted_and_never_garbage) {
    const std::string face = "flood-" + std::to_string(::getpid());
    const fs::path log = dir_ / "flood.log";
    const pid_t player =
            spawn(live_player(face, dir_ / "flood",
                              {"--duration", "3", "--stats-json", (dir_ / "s.json").string()}),
                  log);
    fap::FapFrame wild;
    for (int n = 3; n <= fap::kNumFaps; ++n) {
        wild.set(n, n % 2 == 0 ? 32767 : -32768);
    }
    std::uint64_t sent = 0;
    {
        fap::transport::Participant participant(test_domain());
        fap::transport::FapWriter writer(participant, face);
        ASSERT_TRUE(writer.wait_for_readers(1, 20s)) << slurp(log);
        const auto t0 = std::chrono::steady_clock::now();
        while (std::chrono::steady_clock::now() - t0 < 1s) {  // 1 kHz for a second
            wild.frame_number = static_cast<std::uint32_t>(sent++);
            (void)writer.publish(wild);
            std::this_thread::sleep_for(1ms);
        }
        std::this_thread::sleep_for(200ms);
    }
    ASSERT_EQ(wait_exit(player), 0) << slurp(log);
    const auto stats = nlohmann::json::parse(slurp(dir_ / "s.json"));
    const auto received = stats.at("samples_received").get<std::uint64_t>();
    EXPECT_GT(received, 0U);
    EXPECT_LE(received, sent);
    EXPECT_EQ(stats.at("samples_clamped").get<std::uint64_t>(), received);
    EXPECT_EQ(stats.at("samples_malformed").get<std::uint64_t>(), 0U);
    EXPECT_NE(slurp(log).find("clamping them"), std::string::npos) << slurp(log);
    // The face held is the clamped frame's face, not a torn mesh.
    const std::size_t frames = stats.at("frames");
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05zu.png", frames - 1);
    const cv::Mat last = cv::imread((dir_ / "flood" / name).string());
    ASSERT_FALSE(last.empty());
    fap::FapFrame clamped = wild;
    (void)fap::clamp_to_table(clamped);
    EXPECT_LT(mean_abs_diff(last, render_offline(dir_, clamped)), 0.5);
    RecordProperty("flood_sent", static_cast<int>(sent));
    RecordProperty("flood_received", static_cast<int>(received));
}

TEST_F(PlayerLive, stats_count_every_received_sample) {
    const std::string face = "count-" + std::to_string(::getpid());
    const fs::path log = dir_ / "count.log";
    const fs::path frame_log = dir_ / "frames.csv";
    const pid_t player =
            spawn(live_player(face, dir_ / "count",
                              {"--duration", "3", "--reliable", "--stats-json",
                               (dir_ / "s.json").string(), "--frame-log", frame_log.string()}),
                  log);
    {
        fap::transport::Participant participant(test_domain());
        fap::transport::FapWriter writer(participant, face);
        ASSERT_TRUE(writer.wait_for_readers(1, 20s)) << slurp(log);
        fap::FapFrame f;
        for (int i = 0; i < 30; ++i) {
            f.frame_number = static_cast<std::uint32_t>(i);
            f.set(3, 10 * i);
            (void)writer.publish(f);
            std::this_thread::sleep_for(20ms);
        }
        std::this_thread::sleep_for(300ms);
    }
    ASSERT_EQ(wait_exit(player), 0) << slurp(log);
    const auto stats = nlohmann::json::parse(slurp(dir_ / "s.json"));
    EXPECT_EQ(stats.at("samples_received").get<int>(), 30);
    EXPECT_EQ(stats.at("samples_clamped").get<int>(), 0);
    // The frame log: the video frames before the first face show source frame -1 (not the 32-bit
    // 4294967295 it once wrote), the others a frame that was sent.
    std::istringstream rows(slurp(frame_log));
    std::string row;
    std::getline(rows, row);
    ASSERT_EQ(row, "frame,t_s,source_frame,latency_ms");
    int before_face = 0;
    int with_face = 0;
    while (std::getline(rows, row)) {
        std::istringstream cells(row);
        std::string cell;
        for (int c = 0; c < 3; ++c) {
            std::getline(cells, cell, ',');
        }
        const long long source = std::stoll(cell);
        EXPECT_TRUE(source == -1 || (source >= 0 && source < 30)) << row;
        (source == -1 ? before_face : with_face) += 1;
    }
    EXPECT_GT(before_face, 0) << "the player started before the writer";
    EXPECT_GT(with_face, 0);
}

// Two publishers of one face id (two trackers started with the same --face-id) merge
// into one face. The live loop warns once naming the face and counts it in the stats JSON; two
// faces with a publisher each are not counted.
TEST_F(PlayerLive, two_publishers_of_one_face_are_warned_once_and_counted) {
    const std::uint32_t domain = fap::testing::hold_new_domain();
    const fs::path config = fs::path(FAP_TEST_DATA) / "cyclonedds_loopback.xml";
    const std::string shared = "dup-" + std::to_string(::getpid());
    const std::string solo_a = "solo-a-" + std::to_string(::getpid());
    const std::string solo_b = "solo-b-" + std::to_string(::getpid());
    player::PlayerOptions o;
    o.live = true;
    o.domain = static_cast<int>(domain);
    o.dds_config = config;
    o.out = dir_ / "dup";
    o.stats_json = dir_ / "dup.json";
    o.width = 64;
    o.height = 48;
    o.msaa = 0;
    o.fps = 20.0;
    o.max_frames = 40;
    o.progress = false;
    std::ostringstream out;
    const fap::program::Log log("player_node", fap::program::LogLevel::Info, out);
    std::exception_ptr failure;
    std::thread loop([&] {
        try {
            (void)player::run_player(o, log, [](int w, int h, int msaa) {
                return std::make_unique<player::NullRenderer>(w, h, msaa);
            });
        } catch (...) {
            failure = std::current_exception();
        }
    });
    {
        // Two trackers: a participant each, one face id shared and one of their own.
        fap::transport::Participant first(domain, config);
        fap::transport::Participant second(domain, config);
        fap::transport::FapWriter first_shared(first, shared);
        fap::transport::FapWriter second_shared(second, shared);
        fap::transport::FapWriter first_solo(first, solo_a);
        fap::transport::FapWriter second_solo(second, solo_b);
        for (const auto* w : {&first_shared, &second_shared, &first_solo, &second_solo}) {
            EXPECT_TRUE(w->wait_for_readers(1, 20s)) << "the live loop never subscribed";
        }
        fap::FapFrame f;
        for (int i = 0; i < 10; ++i) {
            f.frame_number = static_cast<std::uint32_t>(i);
            for (auto* w : {&first_shared, &second_shared, &first_solo, &second_solo}) {
                f.set(3, w == &second_shared ? 400 : 0);  // the two streams disagree
                (void)w->publish(f);
            }
            std::this_thread::sleep_for(50ms);
        }
    }
    loop.join();
    ASSERT_FALSE(failure) << out.str();
    const auto stats = nlohmann::json::parse(slurp(o.stats_json));
    EXPECT_EQ(stats.at("faces_with_several_writers").get<int>(), 1) << out.str();
    const std::string text = out.str();
    const std::string warning = "face '" + shared + "' has two or more publishers at once";
    const auto at = text.find(warning);
    EXPECT_NE(at, std::string::npos) << text;
    EXPECT_EQ(text.find(warning, at + 1), std::string::npos) << "warned more than once: " << text;
    EXPECT_EQ(text.find("face '" + solo_a + "' has two"), std::string::npos) << text;
    EXPECT_EQ(text.find("face '" + solo_b + "' has two"), std::string::npos) << text;
}

}  // namespace
