// SPDX-License-Identifier: MIT
// fap_bridge: its VMC as oscdump receives it (Apply last, names, values, the head), the mapping on
// real and known animations, the round trip through oscdump + oscsendfile, and both DDS ends.
#include "bridge_test_util.hpp"

namespace fs = std::filesystem;
using fap::avatar::NameSet;
using namespace fap::testing::bridge;

namespace {

class Bridge : public ::testing::Test {
protected:
    void SetUp() override {
        if (!have("oscdump")) {
            GTEST_SKIP() << "no oscdump (Debian liblo-tools; scripts/setup.sh installs it)";
        }
    }
    fap::testing::TempFolder tmp_;
};

TEST_F(Bridge, each_frame_ends_with_apply_and_carries_only_its_set_in_range) {
    if (!fs::exists(kJoy)) {
        GTEST_SKIP() << "no " << kJoy;
    }
    const auto anim = fap::read_fap_file(kJoy);
    for (const auto set : {NameSet::Vrm0, NameSet::Vrm1, NameSet::Arkit}) {
        const std::string name(fap::avatar::to_string(set));
        const auto n = fap::avatar::names(set);
        const std::set<std::string> allowed(n.begin(), n.end());
        const auto frames = frames_of(send_file(tmp_.path(), kJoy, name));
        ASSERT_EQ(frames.size(), anim.frames.size()) << name << ": every frame arrives";
        std::vector<double> fap3, open;
        for (std::size_t i = 0; i < frames.size(); ++i) {
            const auto& f = frames[i];
            ASSERT_EQ(f.back().path, "/VMC/Ext/Blend/Apply") << name << " frame " << i;
            int applies = 0, vals = 0;
            for (const auto& l : f) {
                applies += l.path == "/VMC/Ext/Blend/Apply";
                if (l.path == "/VMC/Ext/Blend/Val") {
                    ++vals;
                    ASSERT_EQ(l.types, "sf");
                    const std::string s = l.args.at(0).substr(1, l.args[0].size() - 2);
                    EXPECT_TRUE(allowed.contains(s)) << name << ": " << s;
                    const double v = std::stod(l.args.at(1));
                    EXPECT_GE(v, 0.0) << s;
                    EXPECT_LE(v, 1.0) << s;
                }
            }
            EXPECT_EQ(applies, 1) << name << " frame " << i;
            EXPECT_EQ(vals, static_cast<int>(n.size())) << name << " frame " << i;
            const auto q = head_of(f);
            ASSERT_EQ(q.size(), 4u) << name << " frame " << i << ": no Head bone";
            EXPECT_NEAR(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]), 1.0,
                        1e-4);
            fap3.push_back(anim.frames[i].value(3));
            open.push_back(blend_of(f)[set == NameSet::Arkit  ? "JawOpen"
                                       : set == NameSet::Vrm0 ? "A"
                                                              : "aa"]);
        }
        // joy.fap's jaw opens and closes: the mouth-open name follows it.
        EXPECT_GE(pearson(fap3, open), 0.95) << name;
    }
}

TEST_F(Bridge, a_left_eye_blink_closes_the_left_eye_only) {
    std::vector<fap::FapFrame> frames(20);
    for (int i = 0; i < 20; ++i) {
        frames[static_cast<std::size_t>(i)].set(19, i < 10 ? i * 100 : (20 - i) * 100);
        frames[static_cast<std::size_t>(i)].set(20, 0);
    }
    const fs::path fap = write_fap(tmp_.path() / "wink.fap", frames);
    const std::map<std::string, std::pair<std::string, std::string>> lr{
            {"arkit", {"EyeBlinkLeft", "EyeBlinkRight"}},
            {"vrm0", {"Blink_L", "Blink_R"}},
            {"vrm1", {"blinkLeft", "blinkRight"}}};
    for (const auto& [set, names] : lr) {
        const auto got = frames_of(send_file(tmp_.path(), fap, set, "--speed 8"));
        ASSERT_EQ(got.size(), 20u) << set;
        double most_left = 0, most_right = 0;
        for (const auto& f : got) {
            auto b = blend_of(f);
            most_left = std::max(most_left, b[names.first]);
            most_right = std::max(most_right, b[names.second]);
            if (set != "arkit") {
                EXPECT_EQ(b[set == "vrm0" ? "Blink" : "blink"], 0.0) << "both eyes never closed";
            }
        }
        EXPECT_NEAR(most_left, 1000.0 / 1024, 1e-3) << set;
        EXPECT_EQ(most_right, 0.0) << set;
    }
}

TEST_F(Bridge, twenty_degrees_of_head_yaw_is_unity_yaw_minus_twenty) {
    std::vector<fap::FapFrame> frames(3);
    const double rad = 20 * M_PI / 180;
    for (auto& f : frames) {
        f.set(49, static_cast<int>(std::lround(rad * 1e5)));  // to the face's own left
    }
    const auto got = frames_of(send_file(tmp_.path(), write_fap(tmp_.path() / "yaw.fap", frames),
                                         "vrm0", "--speed 8"));
    ASSERT_EQ(got.size(), 3u);
    const auto q = head_of(got[1]);
    ASSERT_EQ(q.size(), 4u);
    // Quaternion.Euler(0, -20, 0): a turn toward -X, the avatar's own left in Unity.
    EXPECT_NEAR(q[0], 0, 1e-5);
    EXPECT_NEAR(q[1], -std::sin(rad / 2), 1e-5);
    EXPECT_NEAR(q[2], 0, 1e-5);
    EXPECT_NEAR(q[3], std::cos(rad / 2), 1e-5);
}

// oscdump's recording of the bridge, replayed by oscsendfile into the bridge's other direction.
TEST_F(Bridge, round_trip_through_oscdump_and_oscsendfile_brings_the_faps_back) {
    if (!have("oscsendfile")) {
        GTEST_SKIP() << "no oscsendfile (Debian liblo-tools)";
    }
    if (!fs::exists(kJoy)) {
        GTEST_SKIP() << "no " << kJoy;
    }
    for (const auto set : {NameSet::Arkit, NameSet::Vrm0, NameSet::Vrm1}) {
        const auto rs = round_trip(tmp_.path(), kJoy, set, "4");
        EXPECT_GE(rs.size(), 10u) << fap::avatar::to_string(set) << ": FAPs that move in joy.fap";
        for (const auto& [fap, r] : rs) {
            EXPECT_GE(r, 0.9) << fap::avatar::to_string(set) << " FAP " << fap;
        }
    }
}

TEST_F(Bridge, follows_a_tracker_on_dds_and_sends_every_frame) {
    if (!fs::exists(kJoy)) {
        GTEST_SKIP() << "no " << kJoy;
    }
    OscDump dump(tmp_.path() / "dds.txt");
    auto out = std::async(std::launch::async, [&] {
        return fap::testing::run_command(bridge() + kDds + " --face-id joy --vmc-port " +
                                         std::to_string(dump.port()) +
                                         " --on-gone exit --duration 30");
    });
    const auto t =
            fap::testing::run_command(std::string(TRACKER_NODE_PATH) + " --input " + kJoy.string() +
                                      " --publish --face-id joy " + "--wait-readers 1" + kDds);
    ASSERT_EQ(t.status, 0) << t.output;
    const auto r = out.get();
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("following face 'joy'"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("face 'joy' went away"), std::string::npos) << r.output;
    auto frames = frames_of(dump.stop());
    ASSERT_FALSE(frames.empty()) << r.output;
    // The last bundle: tracking lost (/VMC/Ext/OK's fourth argument), the neutral face.
    const auto& last = frames.back();
    ASSERT_EQ(last.front().path, "/VMC/Ext/OK");
    EXPECT_EQ(last.front().args, (std::vector<std::string>{"1", "3", "0", "0"}));
    EXPECT_EQ(blend_of(last)["A"], 0.0);
    frames.pop_back();
    // A reader that joins as the writer starts gets the coded stream from an intra packet (the
    // one at the match, or the repeat three packets on): at most the first three are missing.
    const auto anim = fap::read_fap_file(kJoy);
    ASSERT_GE(frames.size(), anim.frames.size() - 3) << r.output;
    ASSERT_LE(frames.size(), anim.frames.size());
    const std::size_t skip = anim.frames.size() - frames.size();
    std::vector<double> fap3, a;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        EXPECT_EQ(frames[i].front().args.back(), "1") << "tracking OK while the face is sent";
        fap3.push_back(anim.frames[skip + i].value(3));
        a.push_back(blend_of(frames[i])["A"]);
    }
    EXPECT_GE(pearson(fap3, a), 0.95);
}

// Two trackers, no --face-id: the bridge follows the first face that arrives and says once that
// it ignores the other (VMC carries one face).
TEST_F(Bridge, follows_one_face_of_two_and_names_the_other_once) {
    if (!fs::exists(kJoy)) {
        GTEST_SKIP() << "no " << kJoy;
    }
    OscDump dump(tmp_.path() / "two.txt");
    auto out = std::async(std::launch::async, [&] {
        return fap::testing::run_command(bridge() + kDds + " --vmc-port " +
                                         std::to_string(dump.port()) + " --max-frames 60" +
                                         " --duration 30");
    });
    // The second face winks the whole time: Blink_L 1 in every frame of it, never in joy.fap.
    std::vector<fap::FapFrame> wink(108);
    for (auto& f : wink) {
        f.set(19, 1024);
    }
    const fs::path winking = write_fap(tmp_.path() / "wink.fap", wink);
    const auto tracker = [&](const std::string& id, const fs::path& file) {
        return std::async(std::launch::async, [&, id, file] {
            return fap::testing::run_command(std::string(TRACKER_NODE_PATH) + " --input " +
                                             file.string() + " --publish --face-id " + id +
                                             " --wait-readers 1" + kDds);
        });
    };
    auto a = tracker("first", kJoy);
    auto b = tracker("second", winking);
    EXPECT_EQ(a.get().status, 0);
    EXPECT_EQ(b.get().status, 0);
    const auto r = out.get();
    ASSERT_EQ(r.status, 0) << r.output;
    const bool first = r.output.find("following face 'first'") != std::string::npos;
    const std::string other = first ? "second" : "first";
    EXPECT_NE(r.output.find(first ? "following face 'first'" : "following face 'second'"),
              std::string::npos)
            << r.output;
    const std::string ignored = "face '" + other + "' ignored while following";
    const auto at = r.output.find(ignored);
    EXPECT_NE(at, std::string::npos) << r.output;
    EXPECT_EQ(r.output.find(ignored, at + 1), std::string::npos) << "said once: " << r.output;
    // Only one face's frames went out, never the two interleaved.
    const auto frames = frames_of(dump.stop());
    EXPECT_EQ(frames.size(), 60u);
    int winks = 0;
    for (const auto& f : frames) {
        winks += blend_of(f)["Blink_L"] == 1.0;
    }
    EXPECT_EQ(winks, first ? 0 : static_cast<int>(frames.size())) << r.output;
}

TEST_F(Bridge, vmc_in_is_published_like_a_tracker_and_a_player_renders_it) {
    if (!have("oscsendfile")) {
        GTEST_SKIP() << "no oscsendfile (Debian liblo-tools)";
    }
    if (!fs::exists(kJoy)) {
        GTEST_SKIP() << "no " << kJoy;
    }
    (void)send_file(tmp_.path(), kJoy, "arkit");
    const fs::path replay = tmp_.path() / "replay.txt";
    ASSERT_EQ(fap::testing::run_command(
                      "sed 's|/VMC/Ext/Blend/Apply *$|/VMC/Ext/Blend/Apply i 0|' " +
                      (tmp_.path() / "dump_arkit.txt").string() + " > " + replay.string())
                      .status,
              0);
    const fs::path got = tmp_.path() / "got.fap";
    auto player = std::async(std::launch::async, [&] {
        return fap::testing::run_command(std::string(PLAYER_NODE_PATH) + " --live --no-render " +
                                         "--face-id phone --record-fap " + got.string() +
                                         " --frames 100 --duration 30" + kDds);
    });
    const int port = free_udp_port();
    auto in = std::async(std::launch::async, [&] {
        return fap::testing::run_command(bridge() + " --from-vmc " + std::to_string(port) +
                                         " --publish --face-id phone --wait-readers 1" +
                                         " --max-frames 108 --duration 30" + kDds);
    });
    std::this_thread::sleep_for(std::chrono::seconds(3));  // both joined
    const auto sent = fap::testing::run_command("oscsendfile 127.0.0.1 " + std::to_string(port) +
                                                " " + replay.string() + " 2");
    ASSERT_EQ(sent.status, 0) << sent.output;
    const auto b = in.get();
    ASSERT_EQ(b.status, 0) << b.output;
    const auto p = player.get();
    ASSERT_EQ(p.status, 0) << p.output;
    const auto anim = fap::read_fap_file(kJoy);
    const auto rec = fap::read_fap_file(got);
    ASSERT_GE(rec.frames.size(), 90u) << p.output;
    // The player got the face from the first coded frame on: match it to the file by number.
    std::vector<double> x, y;
    for (const auto& f : rec.frames) {
        if (f.frame_number < anim.frames.size()) {
            x.push_back(anim.frames[f.frame_number].value(3));
            y.push_back(f.value(3));
        }
    }
    EXPECT_GE(pearson(x, y), 0.9) << p.output;
}

// VMC's rules: a datagram that is not OSC, a message with too few arguments or a name no set
// knows is ignored; what follows still makes frames. Spellings from other senders are accepted.
TEST_F(Bridge, vmc_in_ignores_what_it_cannot_read_and_takes_any_spelling) {
    if (!have("oscsend")) {
        GTEST_SKIP() << "no oscsend (Debian liblo-tools)";
    }
    const int port = free_udp_port();
    const fs::path back = tmp_.path() / "in.fap";
    auto in = std::async(std::launch::async, [&] {
        return fap::testing::run_command(bridge() + " --from-vmc " + std::to_string(port) +
                                         " --fap-out " + back.string() +
                                         " --max-frames 2 --duration 20");
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const std::string to = "oscsend 127.0.0.1 " + std::to_string(port) + " ";
    const std::string garbage =
            "printf 'not osc at all' > /dev/udp/127.0.0.1/" + std::to_string(port);
    for (const std::string& c :
         {garbage, to + "/VMC/Ext/Blend/Val s jawOpen", to + "/VMC/Ext/Blend/Val sf Nonsense 1",
          to + "/VMC/Ext/Blend/Val sf jawOpen 0.5", to + "/VMC/Ext/Blend/Val sf eyeBlink_L 1",
          to + "/VMC/Ext/Blend/Apply", to + "/VMC/Ext/Blend/Val sf JawOpen 0.25",
          to + "/VMC/Ext/Blend/Apply"}) {
        ASSERT_EQ(fap::testing::run_command("bash -c \"" + c + "\"").status, 0) << c;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    const auto r = in.get();
    ASSERT_EQ(r.status, 0) << r.output;
    const auto got = fap::read_fap_file(back);
    ASSERT_EQ(got.frames.size(), 2u) << r.output;
    EXPECT_EQ(got.frames[0].value(3), 540);    // jawOpen 0.5 of FAP 3's 1080
    EXPECT_EQ(got.frames[0].value(19), 1024);  // eyeBlink_L: the left upper lid closed
    EXPECT_EQ(got.frames[0].value(20), 0);
    EXPECT_EQ(got.frames[1].value(3), 270) << "JawOpen and jawOpen are one name";
}

TEST(BridgeCli, bad_command_lines_get_one_line_and_exit_2) {
    for (const std::string args :
         {"--names vrm2", "--from-vmc 39540", "--from-vmc 0 --publish", "--fap x.fap --face-id a",
          "--vmc-port 70000", "--speed 2", "--publish"}) {
        const auto r = fap::testing::run_command(bridge() + " " + args);
        EXPECT_EQ(r.status, 2) << args << ": " << r.output;
        EXPECT_EQ(r.output.rfind("fap_bridge: error: ", 0), 0u) << args << ": " << r.output;
        EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    }
    const auto missing = fap::testing::run_command(bridge() + " --fap /nonexistent/x.fap");
    EXPECT_EQ(missing.status, 1) << missing.output;
    EXPECT_NE(missing.output.find("/nonexistent/x.fap"), std::string::npos) << missing.output;
    const auto help = fap::testing::run_command(bridge() + " --help");
    EXPECT_EQ(help.status, 0);
    EXPECT_NE(help.output.find("--names"), std::string::npos);
}

}  // namespace
