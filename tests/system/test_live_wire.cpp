// SPDX-License-Identifier: MIT
// The whole live path in two processes over loopback DDS: tracker_node replays a real .fap (coded
// or raw), player_node --live records what arrived; a late player gets the face at once.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dds_domain.hpp"
#include "fap/fap_codec.hpp"
#include "fap/fap_file.hpp"
#include "live_test_util.hpp"

namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;
using namespace fapcast_test;

class LiveWire : public ::testing::Test {
protected:
    void SetUp() override {
        unsetenv("CYCLONEDDS_URI");  // both sides use the built-in loopback-only config
        dir_ = fs::temp_directory_path() / ("fapcast_live_wire_" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        anim_ = fs::path(FAP_SHARED_DATA) / "fap" / "copperdong-Xface" / "test.fap";
    }
    void TearDown() override { fs::remove_all(dir_); }

    // A domain and a face of this process's own.
    static std::string domain() { return fap::testing::test_domain_arg(); }
    static std::string face(const std::string& what) {
        return what + "-" + std::to_string(::getpid());
    }

    fs::path dir_;
    fs::path anim_;  // 43 frames at 25 fps, 48 FAPs (Xface's test animation)
};

// Replays anim_ on `wire` into a reliable player that records it; returns the recording.
fap::FapAnimation replay_and_record(const fs::path& dir, const fs::path& anim,
                                    const std::string& domain, const std::string& face,
                                    const std::string& wire, std::size_t frames) {
    const fs::path log = dir / (wire + "_player.log");
    const pid_t player =
            spawn({FAP_PLAYER_NODE, "--live", "--no-render", "--reliable", "--face-id", face,
                   "--domain", domain, "--record-fap", (dir / (wire + ".fap")).string(), "--frames",
                   std::to_string(frames), "--duration", "30", "--stats-json",
                   (dir / (wire + "_player.json")).string(), "--frame-log",
                   (dir / (wire + "_frames.csv")).string()},
                  log);
    // The player subscribes first, so the tracker's wait for a reader is for it.
    EXPECT_TRUE(wait_for_text(log, "live on", 10s)) << slurp(log);
    const pid_t tracker = spawn({FAP_TRACKER_NODE, "--input", anim.string(), "--publish", "--wire",
                                 wire, "--face-id", face, "--domain", domain, "--wait-readers", "1",
                                 "--stats-json", (dir / (wire + "_tracker.json")).string()},
                                dir / (wire + "_tracker.log"));
    EXPECT_EQ(wait_exit(tracker), 0) << slurp(dir / (wire + "_tracker.log"));
    EXPECT_EQ(wait_exit(player), 0) << slurp(log);
    return fap::read_fap_file(dir / (wire + ".fap"));
}

TEST_F(LiveWire, a_replayed_fap_is_recorded_back_within_the_coders_error) {
    if (!fs::exists(anim_)) {
        GTEST_SKIP() << "no " << anim_;
    }
    const fap::FapAnimation sent = fap::read_fap_file(anim_);
    for (const std::string wire : {"coded", "raw"}) {
        const std::string id = face("replay-" + wire);
        const fap::FapAnimation got =
                replay_and_record(dir_, anim_, domain(), id, wire, sent.frames.size());
        // Reliable: every frame, in order, at the file's rate (from the face description).
        ASSERT_EQ(got.frames.size(), sent.frames.size()) << wire;
        EXPECT_DOUBLE_EQ(got.fps, sent.fps) << wire;
        for (std::size_t i = 0; i < sent.frames.size(); ++i) {
            const fap::FapFrame& a = sent.frames[i];
            const fap::FapFrame& b = got.frames[i];
            ASSERT_EQ(a.mask, b.mask) << wire << " frame " << i;
            EXPECT_EQ(a.frame_number, b.frame_number) << wire << " frame " << i;
            for (int fap = 3; fap <= fap::kNumFaps; ++fap) {
                // The coder's default fap_quant 1 keeps every value within half a step.
                const int tolerance = wire == "raw" ? 0 : fap::fap_step(fap, 1) / 2;
                EXPECT_LE(std::abs(a.value(fap) - b.value(fap)), tolerance)
                        << wire << " frame " << i << " FAP " << fap;
            }
        }
        const auto stats =
                nlohmann::json::parse(slurp(dir_ / (wire + "_player.json"))).at("faces").at(id);
        EXPECT_EQ(stats.at("wire"), wire);
        EXPECT_EQ(stats.at("received"), sent.frames.size());
        EXPECT_EQ(stats.at("lost"), 0);
        const auto player = nlohmann::json::parse(slurp(dir_ / (wire + "_player.json")));
        EXPECT_EQ(player.at("latency_ms").at("count"), sent.frames.size());
        EXPECT_EQ(player.at("frames_lost"), 0);
        const auto tracker = nlohmann::json::parse(slurp(dir_ / (wire + "_tracker.json")));
        EXPECT_EQ(tracker.at("frames_published"), sent.frames.size());
        EXPECT_EQ(tracker.at("publish_latency_ms").at("count"), sent.frames.size());
        // --frame-log (--no-render): a row per decoded frame, its source frame and its latency.
        std::istringstream log(slurp(dir_ / (wire + "_frames.csv")));
        std::string row;
        std::getline(log, row);
        EXPECT_EQ(row, "frame,t_s,source_frame,latency_ms");
        std::size_t rows = 0;
        for (; std::getline(log, row); ++rows) {
            std::vector<std::string> cells;
            std::istringstream cs(row);
            for (std::string c; std::getline(cs, c, ',');) {
                cells.push_back(c);
            }
            ASSERT_EQ(cells.size(), 4u) << row;
            ASSERT_LT(rows, sent.frames.size()) << row;
            EXPECT_EQ(std::stoll(cells[0]), static_cast<long long>(rows)) << row;
            EXPECT_EQ(std::stoll(cells[2]), sent.frames[rows].frame_number) << row;
            EXPECT_GE(std::stod(cells[3]), 0.0) << row;
        }
        EXPECT_EQ(rows, sent.frames.size()) << wire;
        RecordProperty(wire + "_latency_ms_median",
                       std::to_string(player.at("latency_ms").at("median").get<double>()));
    }
}

TEST_F(LiveWire, a_player_that_joins_late_gets_the_face_at_once) {
    if (!fs::exists(anim_)) {
        GTEST_SKIP() << "no " << anim_;
    }
    // An intra packet on the first frame only: without the one the writer sends when a reader
    // matches, a late player would never decode a frame.
    const std::string id = face("late");
    const pid_t tracker = spawn({FAP_TRACKER_NODE, "--input", anim_.string(), "--publish", "--loop",
                                 "--intra-period", "0", "--face-id", id, "--domain", domain(),
                                 "--stats-json", (dir_ / "tracker.json").string()},
                                dir_ / "tracker.log");
    std::this_thread::sleep_for(1500ms);  // 37 frames gone by with no reader
    const fs::path log = dir_ / "player.log";
    const pid_t player =
            spawn({FAP_PLAYER_NODE, "--live", "--no-render", "--face-id", id, "--domain", domain(),
                   "--duration", "2", "--stats-json", (dir_ / "player.json").string()},
                  log);
    const auto subscribed = wait_for_text(log, "live on", 10s);
    const auto live = wait_for_text(log, "is live", 10s);
    EXPECT_EQ(wait_exit(player), 0) << slurp(log);
    ::kill(tracker, SIGTERM);
    EXPECT_EQ(wait_exit(tracker), 0) << slurp(dir_ / "tracker.log");
    ASSERT_TRUE(subscribed && live) << slurp(log);
    EXPECT_LE((*live - *subscribed).count(), 1000) << "from the subscription to the first face";
    const auto stats = nlohmann::json::parse(slurp(dir_ / "player.json"));
    const auto& f = stats.at("faces").at(id);
    EXPECT_EQ(f.at("wire"), "coded");
    // A predicted packet or two may arrive before the writer sees the new reader.
    EXPECT_LE(f.at("skipped").get<int>(), 3) << stats.dump();
    EXPECT_GE(stats.at("frames_decoded").get<int>(), 30) << stats.dump();
    const auto sent = nlohmann::json::parse(slurp(dir_ / "tracker.json"));
    // The first packet, and two for each reader that joined (ours, at least).
    EXPECT_GE(sent.at("forced_intra_packets").get<int>(), 2) << sent.dump();
    EXPECT_EQ(sent.at("intra_packets").get<int>(), sent.at("forced_intra_packets").get<int>() + 1)
            << sent.dump();
    RecordProperty("join_to_face_ms", static_cast<int>((*live - *subscribed).count()));
}

}  // namespace
