// SPDX-License-Identifier: MIT
// Multi-party on loopback: 4 senders (4 faces) and 4 players, each player counts every face's
// frames from its stats JSON (raw and coded stream).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "child_process.hpp"
#include "dds_domain.hpp"

namespace {

using namespace std::chrono_literals;
using fap::transport::testing::ChildProcess;

constexpr int kParties = 4;
constexpr int kFrames = 100;

std::string test_domain() { return fap::testing::test_domain_arg(); }

std::string face(int k) { return "party" + std::to_string(k) + "-" + std::to_string(getpid()); }

std::string all_faces() {
    std::string list;
    for (int k = 0; k < kParties; ++k) {
        list += (k > 0 ? "," : "") + face(k);
    }
    return list;
}

// --- the sender and the player: the only lines that name the programs -------------------------
// A sender publishes kFrames frames of one face (reliable, 100 Hz) once the kParties players
// matched; a player receives every face (and decodes the coded stream) until each sent
// kFrames or all are gone, and writes per-face counts (`faces.<id>.received`, `lost`).
std::unique_ptr<ChildProcess> sender(int k, bool coded) {
    std::vector<std::string> args{"publish", "--domain", test_domain(), "--face", face(k)};
    args.insert(args.end(), {"--frames", std::to_string(kFrames), "--period-ms", "10"});
    args.insert(args.end(), {"--wait-readers", std::to_string(kParties), "--timeout-ms", "20000"});
    args.insert(args.end(), {"--hold-ms", "1500"});
    if (coded) {
        args.emplace_back("--coded");
    }
    return std::make_unique<ChildProcess>(FAP_TRANSPORT_PEER, args);
}
std::unique_ptr<ChildProcess> player(const std::filesystem::path& stats, bool coded) {
    std::vector<std::string> args{"subscribe", "--domain", test_domain(), "--faces", all_faces()};
    args.insert(args.end(), {"--frames", std::to_string(kFrames), "--until-gone"});
    args.insert(args.end(), {"--timeout-ms", "30000", "--summary-json", stats.string()});
    if (coded) {
        args.emplace_back("--coded");
    }
    return std::make_unique<ChildProcess>(FAP_TRANSPORT_PEER, args);
}
// -------------------------------------------------------------------------------------------------

class MultiParty : public ::testing::TestWithParam<bool> {
protected:
    void SetUp() override {
        unsetenv("CYCLONEDDS_URI");  // the built-in loopback config, whatever the shell says
        char pattern[] = "/tmp/fap_multi_party_XXXXXX";
        ASSERT_NE(mkdtemp(pattern), nullptr);
        dir_ = pattern;
    }
    void TearDown() override { std::filesystem::remove_all(dir_); }
    std::filesystem::path dir_;
};

TEST_P(MultiParty, four_senders_four_players_every_player_gets_every_face) {
    const bool coded = GetParam();
    std::vector<std::unique_ptr<ChildProcess>> players;
    for (int p = 0; p < kParties; ++p) {
        players.push_back(player(dir_ / ("player" + std::to_string(p) + ".json"), coded));
    }
    for (auto& p : players) {
        ASSERT_EQ(p->read_line(10s), "ready");
    }
    std::vector<std::unique_ptr<ChildProcess>> senders;
    for (int k = 0; k < kParties; ++k) {
        senders.push_back(sender(k, coded));
    }
    for (auto& s : senders) {
        EXPECT_EQ(s->wait(30s), 0);
    }
    for (int p = 0; p < kParties; ++p) {
        SCOPED_TRACE("player " + std::to_string(p));
        EXPECT_EQ(players[p]->wait(30s), 0);
        std::ifstream in(dir_ / ("player" + std::to_string(p) + ".json"));
        ASSERT_TRUE(in) << "no stats JSON";
        const auto stats = nlohmann::json::parse(in);
        EXPECT_EQ(stats.at("samples_received"), kParties * kFrames);
        EXPECT_EQ(stats.at("frames_lost"), 0);
        for (int k = 0; k < kParties; ++k) {
            ASSERT_TRUE(stats.at("faces").contains(face(k))) << face(k) << " never arrived";
            const auto& f = stats["faces"][face(k)];
            EXPECT_EQ(f.at("received"), kFrames) << face(k);
            EXPECT_EQ(f.at("lost"), 0) << face(k);
        }
        EXPECT_EQ(stats.at("faces").size(), static_cast<std::size_t>(kParties));
    }
}

INSTANTIATE_TEST_SUITE_P(Wire, MultiParty, ::testing::Values(false, true),
                         [](const auto& wire) { return wire.param ? "coded" : "raw"; });

}  // namespace
