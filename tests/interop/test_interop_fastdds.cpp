// SPDX-License-Identifier: MIT
// fapcast's topics read and written by another DDS implementation: fastdds_peer (eProsima Fast
// DDS, types from fastddsgen) against tracker_node and player_node (Cyclone DDS), all on loopback
// with unicast discovery, every program on its defaults (no flags for the wire).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dds_domain.hpp"
#include "fap/fap_codec.hpp"
#include "fap/fap_file.hpp"
#include "fap/latency.hpp"
#include "live_test_util.hpp"

namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;
using namespace fapcast_test;

// The last line of `log` that is a JSON object (what fastdds_peer prints when it ends).
nlohmann::json last_json(const fs::path& log) {
    std::istringstream in(slurp(log));
    std::string line;
    std::string last;
    while (std::getline(in, line)) {
        if (!line.empty() && line.front() == '{') {
            last = line;
        }
    }
    return last.empty() ? nlohmann::json() : nlohmann::json::parse(last);
}

class InteropFastDds : public ::testing::Test {
protected:
    void SetUp() override {
        unsetenv("CYCLONEDDS_URI");  // fapcast's side on its built-in loopback-only default
        dir_ = fs::temp_directory_path() / ("fapcast_interop_" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        joy_ = fs::path(FAP_SHARED_DATA) / "fap" / "xface-new" / "joy.fap";
        if (!fs::exists(joy_)) {
            GTEST_SKIP() << "no " << joy_;
        }
        sent_ = fap::read_fap_file(joy_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    static std::string domain() { return fap::testing::test_domain_arg(); }
    static std::string face(const std::string& what) {
        return what + "-" + std::to_string(::getpid());
    }
    static std::vector<std::string> peer(const std::string& mode) {
        return {FAP_FASTDDS_PEER, mode, "--profile", FAP_FASTDDS_PROFILE, "--domain", domain()};
    }

    fs::path dir_;
    fs::path joy_;  // 108 frames at 25 fps, 38 FAPs (Xface's joy)
    fap::FapAnimation sent_;
};

// tracker_node publishes joy.fap on `wire` to a Fast DDS reader and a Cyclone player at once:
// the Fast DDS reader gets every frame, equal to the file (raw) or within the coder's error
// (coded, decoded with fap_core); both report their latency from the frame's source time.
TEST_F(InteropFastDds, fastdds_reader_gets_every_frame_of_both_wires) {
    const std::size_t n = sent_.frames.size();
    for (const std::string wire : {"raw", "coded"}) {
        const std::string id = face("read-" + wire);
        const fs::path peer_log = dir_ / (wire + "_fastdds.log");
        const fs::path got_file = dir_ / (wire + "_fastdds.fap");
        auto args = peer("read");
        args.insert(args.end(), {"--face", id, "--wire", wire, "--frames", std::to_string(n),
                                 "--out", got_file.string(), "--timeout", "30"});
        const pid_t fastdds = spawn(args, peer_log);
        const fs::path player_log = dir_ / (wire + "_player.log");
        const fs::path player_json = dir_ / (wire + "_player.json");
        const pid_t player =
                spawn({FAP_PLAYER_NODE, "--live", "--no-render", "--reliable", "--face-id", id,
                       "--domain", domain(), "--frames", std::to_string(n), "--duration", "30",
                       "--stats-json", player_json.string()},
                      player_log);
        ASSERT_TRUE(wait_for_text(peer_log, "subscribed", 10s)) << slurp(peer_log);
        ASSERT_TRUE(wait_for_text(player_log, "live on", 10s)) << slurp(player_log);
        const fs::path tracker_log = dir_ / (wire + "_tracker.log");
        const pid_t tracker =
                spawn({FAP_TRACKER_NODE, "--input", joy_.string(), "--publish", "--wire", wire,
                       "--face-id", id, "--domain", domain(), "--wait-readers", "2", "--stats-json",
                       (dir_ / (wire + "_tracker.json")).string()},
                      tracker_log);
        EXPECT_EQ(wait_exit(tracker), 0) << slurp(tracker_log);
        EXPECT_EQ(wait_exit(fastdds), 0) << slurp(peer_log);
        EXPECT_EQ(wait_exit(player), 0) << slurp(player_log);
        EXPECT_EQ(slurp(tracker_log).find("matched after 10 s"), std::string::npos)
                << slurp(tracker_log);

        const nlohmann::json report = last_json(peer_log);
        ASSERT_TRUE(report.is_object()) << slurp(peer_log);
        EXPECT_EQ(report.at("samples"), n) << report.dump();  // one sample per frame
        EXPECT_EQ(report.at("frames"), n) << report.dump();
        EXPECT_EQ(report.at("lost"), 0) << report.dump();
        EXPECT_EQ(report.at("skipped"), 0) << report.dump();
        EXPECT_EQ(report.at("corrupt"), 0) << report.dump();
        // The transient-local description, across vendors.
        const auto& d = report.at("description");
        ASSERT_TRUE(d.is_object()) << report.dump();
        EXPECT_EQ(d.at("face_id"), id);
        EXPECT_EQ(d.at("display_name"), "tracker_node " + id);
        EXPECT_DOUBLE_EQ(d.at("fps").get<double>(), sent_.fps);

        const fap::FapAnimation got = fap::read_fap_file(got_file);
        ASSERT_EQ(got.frames.size(), n) << wire;
        for (std::size_t i = 0; i < n; ++i) {
            const fap::FapFrame& a = sent_.frames[i];
            const fap::FapFrame& b = got.frames[i];
            ASSERT_EQ(a.mask, b.mask) << wire << " frame " << i;
            EXPECT_EQ(a.frame_number, b.frame_number) << wire << " frame " << i;
            EXPECT_EQ(a.viseme, b.viseme) << wire << " frame " << i;
            EXPECT_EQ(a.expression, b.expression) << wire << " frame " << i;
            for (int fap = 3; fap <= fap::kNumFaps; ++fap) {
                const int tolerance = wire == "raw" ? 0 : fap::fap_step(fap, 1) / 2;
                EXPECT_LE(std::abs(a.value(fap) - b.value(fap)), tolerance)
                        << wire << " frame " << i << " FAP " << fap;
            }
        }

        // Latency from the frame's source time, the same run, the same tracker.
        const auto stats = nlohmann::json::parse(slurp(player_json));
        EXPECT_EQ(stats.at("frames_decoded"), n) << stats.dump();
        EXPECT_EQ(report.at("latency_count"), n) << report.dump();
        const double fastdds_ms = report.at("latency_ms_median").get<double>();
        const double cyclone_ms = stats.at("latency_ms").at("median").get<double>();
        EXPECT_GE(fastdds_ms, 0.0);
        // Both include the tracker's own time from a frame's source time to its publish.
        const auto sent_stats = nlohmann::json::parse(slurp(dir_ / (wire + "_tracker.json")));
        EXPECT_EQ(sent_stats.at("frames_published"), n);
        const double publish_ms = sent_stats.at("publish_latency_ms").at("median").get<double>();
        std::cout << wire << ": Fast DDS reader " << report.at("frames") << "/" << n
                  << " frames, latency median " << fastdds_ms << " ms; Cyclone player "
                  << stats.at("frames_decoded") << "/" << n << ", median " << cyclone_ms
                  << " ms; tracker's publish median " << publish_ms << " ms" << std::endl;
        RecordProperty(wire + "_fastdds_latency_ms_median", std::to_string(fastdds_ms));
        RecordProperty(wire + "_cyclone_latency_ms_median", std::to_string(cyclone_ms));
    }
}

// Fast DDS publishes joy.fap (its description says 30 frames/s) to a reliable player that
// records it: every frame exactly, at the described rate (so the description matched too).
TEST_F(InteropFastDds, player_records_exactly_what_fastdds_publishes) {
    const std::size_t n = sent_.frames.size();
    const std::string id = face("write");
    const fs::path player_log = dir_ / "player.log";
    const fs::path recorded = dir_ / "recorded.fap";
    const pid_t player = spawn(
            {FAP_PLAYER_NODE, "--live", "--no-render", "--reliable", "--face-id", id, "--domain",
             domain(), "--record-fap", recorded.string(), "--frames", std::to_string(n),
             "--duration", "30", "--stats-json", (dir_ / "player.json").string()},
            player_log);
    ASSERT_TRUE(wait_for_text(player_log, "live on", 10s)) << slurp(player_log);
    const fs::path peer_log = dir_ / "fastdds.log";
    auto args = peer("write");
    args.insert(args.end(),
                {"--face", id, "--input", joy_.string(), "--fps", "30", "--timeout", "20"});
    const pid_t fastdds = spawn(args, peer_log);
    EXPECT_EQ(wait_exit(fastdds), 0) << slurp(peer_log);
    EXPECT_EQ(wait_exit(player), 0) << slurp(player_log);
    EXPECT_EQ(slurp(player_log).find("no description"), std::string::npos) << slurp(player_log);

    const fap::FapAnimation got = fap::read_fap_file(recorded);
    EXPECT_DOUBLE_EQ(got.fps, 30.0) << "the Fast DDS writer's FaceDescription did not arrive";
    ASSERT_EQ(got.frames.size(), n);
    for (std::size_t i = 0; i < n; ++i) {
        fap::FapFrame expected = sent_.frames[i];
        expected.timestamp_ns = got.frames[i].timestamp_ns;  // a .fap holds no source time
        EXPECT_EQ(got.frames[i], expected) << "frame " << i;
    }
    const auto stats = nlohmann::json::parse(slurp(dir_ / "player.json"));
    EXPECT_EQ(stats.at("faces").at(id).at("wire"), "raw");
    EXPECT_EQ(stats.at("samples_malformed"), 0);
}

// Fast DDS publishes joy.fap coded (fapcast's encoder, an intra packet every 25) and leaves out
// packets 30..33, using their numbers: the player sees the gap, drops the predicted packets
// 34..49 and starts again at the intra packet 50, as docs/wire.md says a reader must.
TEST_F(InteropFastDds, player_waits_for_an_intra_packet_after_a_gap_in_fastdds_packets) {
    const std::string id = face("gap");
    constexpr std::size_t kDecodable = 30 + 58;  // 0..29 and 50..107
    const fs::path player_log = dir_ / "player.log";
    const fs::path recorded = dir_ / "recorded.fap";
    const pid_t player = spawn(
            {FAP_PLAYER_NODE, "--live", "--no-render", "--reliable", "--face-id", id, "--domain",
             domain(), "--record-fap", recorded.string(), "--frames", std::to_string(kDecodable),
             "--duration", "30", "--stats-json", (dir_ / "player.json").string()},
            player_log);
    ASSERT_TRUE(wait_for_text(player_log, "live on", 10s)) << slurp(player_log);
    const fs::path peer_log = dir_ / "fastdds.log";
    auto args = peer("write");
    args.insert(args.end(), {"--face", id, "--input", joy_.string(), "--wire", "coded", "--drop",
                             "30-33", "--timeout", "20"});
    const pid_t fastdds = spawn(args, peer_log);
    EXPECT_EQ(wait_exit(fastdds), 0) << slurp(peer_log);
    EXPECT_EQ(wait_exit(player), 0) << slurp(player_log);

    const auto stats = nlohmann::json::parse(slurp(dir_ / "player.json"));
    const auto& f = stats.at("faces").at(id);
    EXPECT_EQ(f.at("wire"), "coded") << stats.dump();
    EXPECT_EQ(f.at("lost"), 4) << stats.dump();
    EXPECT_EQ(f.at("skipped"), 16) << stats.dump();
    EXPECT_EQ(f.at("resyncs"), 1) << stats.dump();
    const fap::FapAnimation got = fap::read_fap_file(recorded);
    ASSERT_EQ(got.frames.size(), kDecodable);
    for (std::size_t i = 0; i < kDecodable; ++i) {
        const fap::FapFrame& a = sent_.frames[i < 30 ? i : i + 20];
        const fap::FapFrame& b = got.frames[i];
        ASSERT_EQ(a.mask, b.mask) << "frame " << i;
        EXPECT_EQ(a.frame_number, b.frame_number) << "frame " << i;
        for (int fap = 3; fap <= fap::kNumFaps; ++fap) {
            EXPECT_LE(std::abs(a.value(fap) - b.value(fap)), fap::fap_step(fap, 1) / 2)
                    << "frame " << i << " FAP " << fap;
        }
    }
}

// A Fast DDS reader that starts after the tracker gets the latched description at once, and
// sees the stream writer's liveliness end within its 500 ms lease when the tracker is killed.
TEST_F(InteropFastDds, late_joiner_gets_the_description_and_sees_a_killed_tracker_go) {
    const std::string id = face("late");
    const fs::path tracker_log = dir_ / "tracker.log";
    const pid_t tracker = spawn({FAP_TRACKER_NODE, "--input", joy_.string(), "--publish", "--loop",
                                 "--face-id", id, "--domain", domain()},
                                tracker_log);
    ASSERT_TRUE(wait_for_text(tracker_log, "replaying", 10s)) << slurp(tracker_log);
    std::this_thread::sleep_for(500ms);  // the description is published long before we join
    const fs::path peer_log = dir_ / "fastdds.log";
    auto args = peer("watch");
    args.insert(args.end(), {"--face", id, "--timeout", "15"});
    const pid_t fastdds = spawn(args, peer_log);
    const bool alive = wait_for_text(peer_log, "alive", 10s).has_value();
    const std::int64_t killed_ns = fap::source_time_now_ns();
    ::kill(tracker, SIGKILL);
    (void)wait_exit(tracker);
    EXPECT_EQ(wait_exit(fastdds), 0) << slurp(peer_log);
    ASSERT_TRUE(alive) << slurp(peer_log);

    const nlohmann::json report = last_json(peer_log);
    ASSERT_TRUE(report.is_object()) << slurp(peer_log);
    const auto& d = report.at("description");
    EXPECT_EQ(d.at("face_id"), id);
    EXPECT_EQ(d.at("display_name"), "tracker_node " + id);
    EXPECT_DOUBLE_EQ(d.at("fps").get<double>(), sent_.fps);
    EXPECT_GT(d.at("irisd0").get<double>(), 0.0);
    EXPECT_GT(d.at("neutral_points").get<int>(), 0);
    // Fast DDS asks for a transient-local sample on its first heartbeat from the writer: at
    // once, or at the writer's next heartbeat when the first one came before it matched.
    const double description_ms = report.at("description_ms").get<double>();
    EXPECT_LT(description_ms, 3000.0) << report.dump();
    const double lost_ms =
            static_cast<double>(report.at("lost_at_ns").get<std::int64_t>() - killed_ns) / 1e6;
    EXPECT_GT(lost_ms, 0.0) << report.dump();
    EXPECT_LT(lost_ms, 1500.0) << report.dump();
    std::cout << "late joiner: description after " << description_ms << " ms; liveliness lost "
              << lost_ms << " ms after SIGKILL\n";
    RecordProperty("description_ms", std::to_string(description_ms));
    RecordProperty("liveliness_lost_ms", std::to_string(lost_ms));
}

}  // namespace
