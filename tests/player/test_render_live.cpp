// SPDX-License-Identifier: MIT
// player_node --live end to end: a FapWriter in this process, player_node subscribing on loopback;
// and run_player's live loop in this process, drawing through NullRenderers.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fap/node/log.hpp"
#include "fap/transport/fap_stream.hpp"
#include "fap/transport/participant.hpp"
#include "player/null_renderer.hpp"
#include "player/player_app.hpp"

namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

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
        for (int i = 0; i < 20; ++i) {  // ~1 s of an open mouth
            open.frame_number = static_cast<std::uint32_t>(i);
            (void)writer.publish(open);
            std::this_thread::sleep_for(50ms);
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
    ASSERT_EQ(std::system(cmd.c_str()), 0);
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

TEST_F(PlayerLive, the_grid_of_tiles_follows_the_faces_that_publish) {
    // No face yet: one tile of the full size. Two faces publishing: a 2x1 grid of half-width
    // tiles, kept when their writers go (the tiles hold the last poses). A domain of its own
    // keeps the faces of other tests out of the grid; both sides use the loopback config file.
    const auto domain = static_cast<std::uint32_t>(100 + ::getpid() % 100);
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
    const fap::node::Log log("player_node", fap::node::LogLevel::Info, out);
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

}  // namespace
