// SPDX-License-Identifier: MIT
// DDS Security end to end (--secure DIR): only the permitted player reads the face, and neither a
// participant without an identity nor one without permissions can read or inject frames.
// Real processes on loopback; the PKI comes from scripts/make_security.sh (skipped without
// openssl or Cyclone's security plugins).
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "dds_domain.hpp"
#include "fap/error.hpp"
#include "fap/transport/transport.hpp"

namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
namespace ft = fap::transport;
using ft::testing::ChildProcess;

using fap::testing::test_domain;

std::string unique_face(const char* what) {
    static std::atomic<int> counter{0};
    return std::string(what) + "-" + std::to_string(getpid()) + "-" + std::to_string(counter++);
}

// Debian's libddsc loads the plugins from its own directory (libddsc0debian); elsewhere they
// are on the library path.
bool security_plugins_present() {
    if (void* h = dlopen("libdds_security_auth.so", RTLD_LAZY)) {
        dlclose(h);
        return true;
    }
    std::error_code ec;
    for (const auto& e : fs::directory_iterator("/usr/lib", ec)) {
        if (fs::exists(e.path() / "libddsc0debian" / "libdds_security_auth.so", ec)) {
            return true;
        }
    }
    return false;
}

std::string slurp(const fs::path& file) {
    std::ifstream in(file);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// The N of a "key=N" line of a peer (-1 when absent).
int count_in(const std::optional<std::string>& line, const std::string& key) {
    if (!line || line->rfind(key + "=", 0) != 0) {
        return -1;
    }
    return std::stoi(line->substr(key.size() + 1));
}

class Secure : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        if (std::system("command -v openssl >/dev/null 2>&1") != 0) {
            skip_ = "openssl not installed";
            return;
        }
        if (!security_plugins_present()) {
            skip_ = "Cyclone DDS security plugins (libdds_security_auth.so) not found";
            return;
        }
        pki_ = fs::temp_directory_path() / ("fapcast_pki_" + std::to_string(getpid()));
        fs::remove_all(pki_);
        const std::string cmd = std::string(FAP_MAKE_SECURITY) + " " + pki_.string() + " > " +
                                pki_.string() + ".log 2>&1";
        make_status_ = std::system(cmd.c_str());
    }
    static void TearDownTestSuite() {
        if (!pki_.empty()) {
            fs::remove_all(pki_);
            fs::remove(pki_.string() + ".log");
        }
    }
    void SetUp() override {
        if (!skip_.empty()) {
            GTEST_SKIP() << skip_;
        }
        ASSERT_EQ(make_status_, 0) << slurp(pki_.string() + ".log");
        unsetenv("CYCLONEDDS_URI");  // loopback only, whatever the shell says
    }

    static std::string dir(const char* who) { return (pki_ / who).string(); }

    // A peer on this test's domain; `who` empty: no --secure.
    static std::unique_ptr<ChildProcess> peer(const std::string& mode, const std::string& face,
                                              const std::string& who,
                                              std::vector<std::string> extra) {
        std::vector<std::string> args{mode, "--domain", std::to_string(test_domain()), "--face",
                                      face};
        if (!who.empty()) {
            args.insert(args.end(), {"--secure", dir(who.c_str())});
        }
        args.insert(args.end(), extra.begin(), extra.end());
        return std::make_unique<ChildProcess>(FAP_TRANSPORT_PEER, args);
    }

    static inline std::string skip_;
    static inline fs::path pki_;
    static inline int make_status_ = -1;
};

TEST_F(Secure, the_permitted_player_reads_every_frame_and_nobody_else_reads_any) {
    const std::string face = unique_face("secret");
    constexpr int kFrames = 100;
    auto player = peer("subscribe", face, "player",
                       {"--frames", std::to_string(kFrames), "--timeout-ms", "20000"});
    // Eavesdroppers: no identity at all; an identity with self-signed ("forged") permissions;
    // an identity whose genuine permissions deny the fapcast topics.
    auto plain = peer("subscribe", face, "", {"--frames", "1", "--timeout-ms", "6000"});
    auto forger = peer("subscribe", face, "forger", {"--frames", "1", "--timeout-ms", "6000"});
    auto mallory = peer("subscribe", face, "mallory", {"--frames", "1", "--timeout-ms", "6000"});
    ASSERT_EQ(player->read_line(10s), "ready");
    ASSERT_EQ(plain->read_line(10s), "ready");
    ASSERT_EQ(forger->read_line(10s), "ready");
    const auto mallory_says = mallory->read_line(10s);
    ASSERT_TRUE(mallory_says.has_value());
    // It may join the domain, but not even create the topic.
    EXPECT_NE(mallory_says->find("refused: dds_create_topic(fapcast_FapStream): Not Allowed By "
                                 "Security"),
              std::string::npos)
            << *mallory_says;
    EXPECT_EQ(mallory->wait(5s), 3);

    auto tracker = peer("publish", face, "tracker",
                        {"--frames", std::to_string(kFrames), "--period-ms", "20", "--wait-readers",
                         "1", "--hold-ms", "300"});
    ASSERT_EQ(tracker->read_line(10s), "ready");
    EXPECT_EQ(player->read_line(20s), "received=100 in_order=1 exact=1");
    EXPECT_EQ(plain->read_line(10s), "received=0 in_order=1 exact=1");
    EXPECT_EQ(forger->read_line(10s), "received=0 in_order=1 exact=1");
    // The player saw the forger try and refused it (Cyclone: its permissions are not signed by
    // our permissions CA). The participant without an identity is never even answered.
    const int player_refused = count_in(player->read_line(5s), "rejected_participants");
    EXPECT_GE(player_refused, 1);
    RecordProperty("player_refused_participants", player_refused);
    EXPECT_EQ(player->wait(5s), 0);
    EXPECT_EQ(tracker->wait(10s), 0);
}

TEST_F(Secure, unauthorised_writers_inject_nothing_into_the_permitted_player) {
    const std::string face = unique_face("inject");
    constexpr int kFrames = 60;
    // The permitted player waits 6 s for any frame of the face.
    auto player = peer("subscribe", face, "player", {"--frames", "1", "--timeout-ms", "6000"});
    // Controls, so this test can fail: the same injectors do reach readers of their own kind.
    auto plain_control = peer("subscribe", face, "",
                              {"--frames", std::to_string(kFrames), "--timeout-ms", "15000"});
    auto forger_control = peer("subscribe", face, "forger",
                               {"--frames", std::to_string(kFrames), "--timeout-ms", "15000"});
    ASSERT_EQ(player->read_line(10s), "ready");
    ASSERT_EQ(plain_control->read_line(10s), "ready");
    ASSERT_EQ(forger_control->read_line(10s), "ready");

    const std::vector<std::string> inject{"--frames",       std::to_string(kFrames),
                                          "--period-ms",    "20",
                                          "--wait-readers", "1",
                                          "--hold-ms",      "200"};
    auto plain = peer("publish", face, "", inject);
    auto forger = peer("publish", face, "forger", inject);
    auto mallory = peer("publish", face, "mallory", inject);
    ASSERT_EQ(plain->read_line(10s), "ready");
    ASSERT_EQ(forger->read_line(10s), "ready");
    const auto mallory_says = mallory->read_line(10s);
    ASSERT_TRUE(mallory_says.has_value());
    EXPECT_NE(mallory_says->find("refused: dds_create_topic(fapcast_"), std::string::npos)
            << *mallory_says;
    EXPECT_NE(mallory_says->find("Not Allowed By Security"), std::string::npos) << *mallory_says;
    EXPECT_EQ(mallory->wait(5s), 3);

    // Each injector wrote all its frames, and only its control read them: the permitted
    // player's reader never matched it.
    EXPECT_EQ(plain->read_line(15s), "published=60 max_matched_readers=1");
    EXPECT_EQ(forger->read_line(15s), "published=60 max_matched_readers=1");
    EXPECT_EQ(plain_control->read_line(15s), "received=60 in_order=1 exact=1");
    EXPECT_EQ(forger_control->read_line(15s), "received=60 in_order=1 exact=1");
    EXPECT_EQ(player->read_line(15s), "received=0 in_order=1 exact=1");
    const int player_refused = count_in(player->read_line(5s), "rejected_participants");
    EXPECT_GE(player_refused, 1) << "the forger's attempt left no trace";
    RecordProperty("player_refused_participants", player_refused);
}

TEST_F(Secure, player_node_and_the_tracker_identity) {
    // player_node --secure: renders the permitted tracker's face; an injector changes nothing.
    const fs::path work = pki_ / "player_node";
    fs::create_directories(work);
    const std::string face = unique_face("node");
    const auto run_player = [&](const std::string& name) {
        return std::string(FAP_PLAYER_NODE) + " --live --secure " + dir("player") + " --domain " +
               std::to_string(test_domain()) + " --face-id " + face +
               " --duration 4 --fps 10 --size 64x48 --msaa 0 --no-progress --out " +
               (work / name).string() + " > " + (work / (name + ".log")).string() + " 2>&1";
    };
    for (const bool permitted : {true, false}) {
        const std::string name = permitted ? "permitted" : "injected";
        std::atomic<int> status{-1};
        std::thread player([&] { status = std::system(run_player(name).c_str()); });
        // The plain injector cannot see the player, so it cannot wait for it: it just sends.
        auto sender = permitted
                              ? peer("publish", face, "tracker",
                                     {"--frames", "40", "--period-ms", "50", "--wait-readers", "1",
                                      "--hold-ms", "200"})
                              : peer("publish", face, "", {"--frames", "60", "--period-ms", "50"});
        auto forger = permitted ? nullptr
                                : peer("publish", face, "forger",
                                       {"--frames", "60", "--period-ms", "50"});
        EXPECT_EQ(sender->read_line(20s), "ready");
        player.join();
        const std::string log = slurp(work / (name + ".log"));
        // The injected player received nothing: it says so in its exit status.
        EXPECT_TRUE(WIFEXITED(status.load())) << log;
        EXPECT_EQ(WEXITSTATUS(status.load()), permitted ? 0 : 3) << log;
        EXPECT_NE(log.find("DDS Security on"), std::string::npos) << log;
        const bool live = log.find("face '" + face + "' is live") != std::string::npos;
        EXPECT_EQ(live, permitted) << log;
        if (!permitted) {
            EXPECT_EQ(log.find("DDS Security refused 0 remote"), std::string::npos) << log;
        }
    }
}

TEST_F(Secure, tracker_node_reaches_the_secure_player_node_only) {
    // The real sender: tracker_node --publish --secure on 50 frames of franck.webm in real time,
    // to a secure player_node and a plain one on the same domain and face.
    const fs::path clip = fs::path(FAP_SHARED_DATA) / "video" / "franck.webm";
    if (!fs::exists(clip)) {
        GTEST_SKIP() << clip << " not found (FAP_SHARED_DATA)";
    }
    const fs::path work = pki_ / "nodes";
    fs::create_directories(work);
    const std::string face = unique_face("franck");
    const std::string common = " --domain " + std::to_string(test_domain()) + " --face-id " + face;
    const auto player_cmd = [&](const std::string& name, const std::string& secure) {
        return std::string(FAP_PLAYER_NODE) + " --live" + secure + common +
               " --duration 6 --fps 10 --size 64x48 --msaa 0 --no-progress --out " +
               (work / (name + ".mp4")).string() + " > " + (work / (name + ".log")).string() +
               " 2>&1";
    };
    std::atomic<int> secure_status{-1}, plain_status{-1};
    std::thread secure_player([&] {
        secure_status = std::system(player_cmd("secure", " --secure " + dir("player")).c_str());
    });
    std::thread plain_player([&] { plain_status = std::system(player_cmd("plain", "").c_str()); });
    const std::string tracker = std::string(FAP_TRACKER_NODE) + " --input " + clip.string() +
                                " --auto-init --max-frames 50 --realtime --publish --wait-readers 1"
                                " --secure " +
                                dir("tracker") + common + " > " + (work / "tracker.log").string() +
                                " 2>&1";
    const int tracker_status = std::system(tracker.c_str());
    secure_player.join();
    plain_player.join();
    const std::string tracker_log = slurp(work / "tracker.log");
    const std::string secure_log = slurp(work / "secure.log");
    const std::string plain_log = slurp(work / "plain.log");
    EXPECT_EQ(tracker_status, 0) << tracker_log;
    EXPECT_NE(tracker_log.find("DDS Security on"), std::string::npos) << tracker_log;
    EXPECT_NE(tracker_log.find("done: 50 frames"), std::string::npos) << tracker_log;
    EXPECT_EQ(secure_status.load(), 0) << secure_log;
    EXPECT_TRUE(WIFEXITED(plain_status.load())) << plain_log;
    EXPECT_EQ(WEXITSTATUS(plain_status.load()), 3) << plain_log;  // nothing arrived
    const std::string live = "face '" + face + "' is live";
    EXPECT_NE(secure_log.find(live), std::string::npos) << secure_log;
    EXPECT_EQ(plain_log.find(live), std::string::npos) << plain_log;
}

TEST_F(Secure, the_nodes_name_a_bad_secure_dir_and_fail) {
    const fs::path broken = pki_ / "broken";
    fs::create_directories(broken);
    for (const char* f : {"identity_ca.pem", "identity.pem", "identity_key.pem",
                          "permissions_ca.pem", "governance.p7s"}) {
        fs::copy_file(pki_ / "player" / f, broken / f, fs::copy_options::overwrite_existing);
    }
    const fs::path log = pki_ / "bad.log";
    const auto run = [&](const std::string& cmd) {
        const int status = std::system((cmd + " > " + log.string() + " 2>&1").c_str());
        return std::pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(log));
    };
    const std::string missing = (pki_ / "nowhere").string();
    const std::string player = std::string(FAP_PLAYER_NODE) + " --live --no-progress --out " +
                               (pki_ / "x").string() + " --secure ";
    const std::string tracker =
            std::string(FAP_TRACKER_NODE) + " --input nothing.webm --auto-init --publish --secure ";
    for (const std::string& node : {player, tracker}) {
        auto [rc, out] = run(node + missing);
        EXPECT_EQ(rc, 1) << out;
        EXPECT_NE(out.find("--secure '" + missing + "': no such directory"), std::string::npos)
                << out;
        std::tie(rc, out) = run(node + broken.string());
        EXPECT_EQ(rc, 1) << out;
        EXPECT_NE(out.find((broken / "permissions.p7s").string() + "' is missing (expected this "
                                                                   "identity's permissions"),
                  std::string::npos)
                << out;
    }
    // A key where the certificate belongs.
    fs::copy_file(pki_ / "player" / "permissions.p7s", broken / "permissions.p7s");
    fs::copy_file(pki_ / "player" / "identity_key.pem", broken / "identity.pem",
                  fs::copy_options::overwrite_existing);
    const auto [rc, out] = run(player + broken.string());
    EXPECT_EQ(rc, 1) << out;
    EXPECT_NE(out.find("identity.pem' has no '-----BEGIN CERTIFICATE-----' (expected this "
                       "participant's identity certificate"),
              std::string::npos)
            << out;
}

// No PKI needed: the checks before Cyclone sees the directory.
TEST(SecurityFiles, errors_name_the_file_and_what_was_expected) {
    const fs::path d = fs::temp_directory_path() / ("fapcast_secfiles_" + std::to_string(getpid()));
    fs::remove_all(d);
    const auto message = [&] {
        try {
            (void)ft::security_files(d);
        } catch (const fap::InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message().find("no such directory"), std::string::npos) << message();
    {
        std::ofstream(d.string()) << "x";
        EXPECT_NE(message().find("not a directory"), std::string::npos) << message();
        fs::remove(d);
    }
    fs::create_directories(d);
    const std::vector<std::pair<const char*, const char*>> files{
            {"identity_ca.pem", "-----BEGIN CERTIFICATE-----\n"},
            {"identity.pem", "-----BEGIN CERTIFICATE-----\n"},
            {"identity_key.pem", "-----BEGIN PRIVATE KEY-----\n"},
            {"permissions_ca.pem", "-----BEGIN CERTIFICATE-----\n"},
            {"governance.p7s", "Content-Type: multipart/signed;\n"},
            {"permissions.p7s", "Content-Type: multipart/signed;\n"}};
    for (const auto& [name, content] : files) {
        EXPECT_NE(message().find((d / name).string() + "' is missing (expected "),
                  std::string::npos)
                << message();
        fs::create_directory(d / name);
        EXPECT_NE(message().find((d / name).string() + "' is not a regular file"),
                  std::string::npos)
                << message();
        fs::remove(d / name);
        std::ofstream(d / name) << "junk\n";
        EXPECT_NE(message().find((d / name).string() + "' has no '"), std::string::npos)
                << message();
        std::ofstream(d / name) << content;
    }
    // The markers alone are not a certificate (the files' contents: Secure.* below).
    EXPECT_NE(message().find((d / "identity_ca.pem").string() +
                             "' is not a certificate OpenSSL can read"),
              std::string::npos)
            << message();
    fs::remove_all(d);
}

// The identity's key and certificate are checked against each other and the identity CA before
// any participant exists: a key of another identity, or a certificate of another CA, is named.
TEST_F(Secure, a_key_of_another_identity_or_a_foreign_certificate_is_named_before_dds_starts) {
    const auto message = [](const fs::path& d) {
        try {
            const auto files = ft::security_files(d);
            EXPECT_TRUE(files.permissions.is_absolute());
            EXPECT_EQ(files.identity_key.filename(), "identity_key.pem");
        } catch (const fap::InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    for (const char* who : {"tracker", "player", "mallory", "forger"}) {
        EXPECT_EQ(message(pki_ / who), "no error") << who;
    }
    const fs::path wrong_key = pki_ / "wrong_key";
    fs::create_directories(wrong_key);
    for (const auto& e : fs::directory_iterator(pki_ / "player")) {
        fs::copy_file(e.path(), wrong_key / e.path().filename(),
                      fs::copy_options::overwrite_existing);
    }
    fs::copy_file(pki_ / "tracker" / "identity_key.pem", wrong_key / "identity_key.pem",
                  fs::copy_options::overwrite_existing);
    EXPECT_NE(message(wrong_key).find((wrong_key / "identity_key.pem").string() +
                                      "' is not the key of '" +
                                      (wrong_key / "identity.pem").string() + "'"),
              std::string::npos)
            << message(wrong_key);

    // A certificate and its own key, self-signed: not of the identity CA.
    const fs::path foreign = pki_ / "foreign";
    fs::create_directories(foreign);
    for (const auto& e : fs::directory_iterator(pki_ / "player")) {
        fs::copy_file(e.path(), foreign / e.path().filename(),
                      fs::copy_options::overwrite_existing);
    }
    const std::string make =
            "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 "
            "-nodes -days 2 -subj /CN=player/O=fapcast -keyout " +
            (foreign / "identity_key.pem").string() + " -out " +
            (foreign / "identity.pem").string() + " > /dev/null 2>&1";
    ASSERT_EQ(std::system(make.c_str()), 0);
    EXPECT_NE(message(foreign).find((foreign / "identity.pem").string() +
                                    "' does not chain to the identity CA '" +
                                    (foreign / "identity_ca.pem").string() + "'"),
              std::string::npos)
            << message(foreign);

    // Both nodes refuse the wrong key before they run (today: "DDS Security on", exit 0).
    const fs::path log = pki_ / "wrong_key.log";
    const auto run = [&](const std::string& cmd) {
        const int status = std::system((cmd + " > " + log.string() + " 2>&1").c_str());
        return std::pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(log));
    };
    const std::string dds = " --domain " + std::to_string(test_domain()) + " --secure ";
    for (const std::string& node :
         {std::string(FAP_PLAYER_NODE) + " --live --no-render --duration 3" + dds,
          std::string(FAP_TRACKER_NODE) + " --input " + (pki_ / "nothing.webm").string() +
                  " --auto-init --publish" + dds}) {
        const auto [rc, out] = run(node + wrong_key.string());
        EXPECT_EQ(rc, 1) << node << "\n" << out;
        EXPECT_NE(out.find("' is not the key of '"), std::string::npos) << out;
        EXPECT_EQ(out.find("DDS Security on"), std::string::npos) << out;
    }
}

}  // namespace
