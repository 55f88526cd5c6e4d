// SPDX-License-Identifier: MIT
// fap_bridge: its VMC as oscdump receives it (Apply last, names, values, the head), the mapping on
// real and known animations, the round trip through oscdump + oscsendfile, and both DDS ends.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dds_domain.hpp"
#include "fap/avatar/vmc_mapping.hpp"
#include "fap/fap_file.hpp"
#include "run_command.hpp"
#include "temp_folder.hpp"

namespace fs = std::filesystem;
using fap::avatar::NameSet;

namespace {

const fs::path kJoy = fs::path(FAP_SHARED_DATA) / "fap" / "xface-new" / "joy.fap";
const std::string kDds = std::string(" --dds-config ") + FAP_TEST_DATA +
                         "/cyclonedds_loopback.xml --domain " + fap::testing::test_domain_arg();

bool have(const char* tool) {
    return fap::testing::run_command(std::string("command -v ") + tool + " >/dev/null").status == 0;
}

// A UDP port on loopback nobody holds now.
int free_udp_port() {
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t n = sizeof sa;
    (void)::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa);
    (void)::getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &n);
    ::close(fd);
    return ntohs(sa.sin_port);
}

// One line of `oscdump -L`: "%08x.%08x <path> <types> <args...>".
struct OscLine {
    std::string tag, path, types;
    std::vector<std::string> args;
};

// oscdump -L PORT writing into a file, until stop().
class OscDump {
public:
    explicit OscDump(const fs::path& out) : out_(out), port_(free_udp_port()) {
        pid_ = ::fork();
        if (pid_ == 0) {
            const std::string o = out.string();
            (void)!std::freopen(o.c_str(), "w", stdout);
            const std::string p = std::to_string(port_);
            ::execlp("oscdump", "oscdump", "-L", p.c_str(), static_cast<char*>(nullptr));
            std::_Exit(127);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(300));  // bound by then
    }
    ~OscDump() { stop(); }
    [[nodiscard]] int port() const { return port_; }
    std::vector<OscLine> stop() {
        if (pid_ > 0) {
            std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the last datagrams
            ::kill(pid_, SIGTERM);
            ::waitpid(pid_, nullptr, 0);
            pid_ = -1;
        }
        std::vector<OscLine> lines;
        std::ifstream in(out_);
        for (std::string line; std::getline(in, line);) {
            std::istringstream is(line);
            OscLine l;
            is >> l.tag >> l.path >> l.types;
            if (l.path == "/VMC/Ext/Blend/Apply") {
                l.types.clear();  // no type tags: the next field is not one
            }
            for (std::string a; is >> a;) {
                l.args.push_back(a);
            }
            lines.push_back(l);
        }
        return lines;
    }

private:
    fs::path out_;
    int port_;
    pid_t pid_ = -1;
};

// The frames of a recording: the lines of one time tag, in order (all a frame's bundles share
// its tag).
std::vector<std::vector<OscLine>> frames_of(const std::vector<OscLine>& lines) {
    std::vector<std::vector<OscLine>> frames;
    for (const auto& l : lines) {
        if (frames.empty() || frames.back().front().tag != l.tag) {
            frames.emplace_back();
        }
        frames.back().push_back(l);
    }
    return frames;
}

std::map<std::string, double> blend_of(const std::vector<OscLine>& frame) {
    std::map<std::string, double> v;
    for (const auto& l : frame) {
        if (l.path == "/VMC/Ext/Blend/Val" && l.args.size() == 2) {
            v[l.args[0].substr(1, l.args[0].size() - 2)] = std::stod(l.args[1]);
        }
    }
    return v;
}

std::vector<double> head_of(const std::vector<OscLine>& frame, const std::string& bone = "Head") {
    for (const auto& l : frame) {
        if (l.path == "/VMC/Ext/Bone/Pos" && l.args.size() == 8 &&
            l.args[0] == "\"" + bone + "\"") {
            std::vector<double> q;
            for (int i = 4; i < 8; ++i) {
                q.push_back(std::stod(l.args[static_cast<std::size_t>(i)]));
            }
            return q;
        }
    }
    return {};
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
    const auto n = static_cast<double>(x.size());
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        mx += x[i] / n;
        my += y[i] / n;
    }
    double sxy = 0, sxx = 0, syy = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx) * (x[i] - mx);
        syy += (y[i] - my) * (y[i] - my);
    }
    return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0;
}

std::string bridge() { return FAP_BRIDGE_PATH; }

// Sends `fap` to a fresh oscdump with `names`; the recorded lines.
std::vector<OscLine> send_file(const fs::path& dir, const fs::path& fap, const std::string& names,
                               const std::string& extra = "--speed 4") {
    OscDump dump(dir / ("dump_" + names + ".txt"));
    const auto r = fap::testing::run_command(bridge() + " --fap " + fap.string() + " --vmc-port " +
                                             std::to_string(dump.port()) + " --names " + names +
                                             " " + extra);
    EXPECT_EQ(r.status, 0) << r.output;
    return dump.stop();
}

fs::path write_fap(const fs::path& path, const std::vector<fap::FapFrame>& frames) {
    fap::FapAnimation a;
    a.fps = 25;
    a.frames = frames;
    for (std::size_t i = 0; i < a.frames.size(); ++i) {
        a.frames[i].frame_number = static_cast<std::uint32_t>(i);
    }
    fap::write_fap_file(path, a);
    return path;
}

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
    const auto anim = fap::read_fap_file(kJoy);
    for (const auto set : {NameSet::Arkit, NameSet::Vrm0, NameSet::Vrm1}) {
        const std::string name(fap::avatar::to_string(set));
        (void)send_file(tmp_.path(), kJoy, name);
        // oscsendfile 0.31 cannot send a message without arguments (it reuses the previous
        // line's type tags and stops): give Apply one, which VMC receivers ignore.
        const fs::path dump = tmp_.path() / ("dump_" + name + ".txt");
        const fs::path replay = tmp_.path() / ("replay_" + name + ".txt");
        ASSERT_EQ(fap::testing::run_command("sed 's|/VMC/Ext/Blend/Apply *$|/VMC/Ext/Blend/Apply "
                                            "i 0|' " +
                                            dump.string() + " > " + replay.string())
                          .status,
                  0);
        const int port = free_udp_port();
        const fs::path back = tmp_.path() / ("back_" + name + ".fap");
        auto in = std::async(std::launch::async, [&] {
            return fap::testing::run_command(bridge() + " --from-vmc " + std::to_string(port) +
                                             " --fap-out " + back.string() + " --max-frames " +
                                             std::to_string(anim.frames.size()) + " --duration 20");
        });
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
        const auto sent = fap::testing::run_command(
                "oscsendfile 127.0.0.1 " + std::to_string(port) + " " + replay.string() + " 4");
        ASSERT_EQ(sent.status, 0) << sent.output;
        const auto r = in.get();
        ASSERT_EQ(r.status, 0) << r.output;
        const auto got = fap::read_fap_file(back);
        ASSERT_EQ(got.frames.size(), anim.frames.size()) << name << ": " << r.output;
        auto carried = fap::avatar::carried_faps(set);
        carried.insert(carried.end(), {48, 49, 50});  // the Head bone
        int checked = 0;
        for (const int fap : carried) {
            std::vector<double> x, y;
            for (std::size_t i = 0; i < got.frames.size(); ++i) {
                x.push_back(anim.frames[i].value(fap));
                y.push_back(got.frames[i].value(fap));
            }
            if (*std::min_element(x.begin(), x.end()) == *std::max_element(x.begin(), x.end())) {
                continue;  // not moved in joy.fap
            }
            ++checked;
            EXPECT_GE(pearson(x, y), 0.9) << name << " FAP " << fap;
        }
        EXPECT_GE(checked, 10) << name;
    }
}

// tracker_node replays joy.fap onto DDS (coded); the bridge follows it and, when the tracker's
// writer goes, sends the neutral face with tracking status 0 and ends (--on-gone exit).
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
