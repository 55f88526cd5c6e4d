// SPDX-License-Identifier: MIT
// What fap_bridge's integration suites share: oscdump as a receiver, its lines grouped into
// frames, a free loopback port, running the bridge on a file, Pearson's r.
#pragma once

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "dds_domain.hpp"
#include "fap/avatar/vmc_mapping.hpp"
#include "fap/fap_file.hpp"
#include "run_command.hpp"
#include "temp_folder.hpp"

namespace fap::testing::bridge {

namespace fs = std::filesystem;
using fap::avatar::NameSet;

const fs::path kJoy = fs::path(FAP_SHARED_DATA) / "fap" / "xface-new" / "joy.fap";
const std::string kDds = std::string(" --dds-config ") + FAP_TEST_DATA +
                         "/cyclonedds_loopback.xml --domain " + fap::testing::test_domain_arg();

inline bool have(const char* tool) {
    return fap::testing::run_command(std::string("command -v ") + tool + " >/dev/null").status == 0;
}

// A UDP port on loopback nobody holds now, above the kernel's ephemeral range (32768-60999) and
// the DDS domains' ports (below 33000): an ephemeral port the kernel gave here and released could
// go to another test's sender (oscsendfile, a DDS participant) before the bridge binds it.
inline int free_udp_port() {
    static std::mt19937 rng(static_cast<unsigned>(::getpid()) * 2654435761u);
    for (int attempt = 0; attempt < 200; ++attempt) {
        const int port = std::uniform_int_distribution<int>(61000, 65500)(rng);
        const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
        sockaddr_in sa{};
        sa.sin_family = AF_INET;
        sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        sa.sin_port = htons(static_cast<std::uint16_t>(port));
        const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) == 0;
        ::close(fd);
        if (ok) {
            return port;
        }
    }
    throw std::runtime_error("no free UDP port in 61000-65500");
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
        std::fflush(stdout);  // a child would flush our buffer a second time in freopen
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
inline std::vector<std::vector<OscLine>> frames_of(const std::vector<OscLine>& lines) {
    std::vector<std::vector<OscLine>> frames;
    for (const auto& l : lines) {
        if (frames.empty() || frames.back().front().tag != l.tag) {
            frames.emplace_back();
        }
        frames.back().push_back(l);
    }
    return frames;
}

inline std::map<std::string, double> blend_of(const std::vector<OscLine>& frame) {
    std::map<std::string, double> v;
    for (const auto& l : frame) {
        if (l.path == "/VMC/Ext/Blend/Val" && l.args.size() == 2) {
            v[l.args[0].substr(1, l.args[0].size() - 2)] = std::stod(l.args[1]);
        }
    }
    return v;
}

inline std::vector<double> head_of(const std::vector<OscLine>& frame,
                                   const std::string& bone = "Head") {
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

inline double pearson(const std::vector<double>& x, const std::vector<double>& y) {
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

inline std::string bridge() { return FAP_BRIDGE_PATH; }

// Sends `fap` to a fresh oscdump with `names`; the recorded lines.
inline std::vector<OscLine> send_file(const fs::path& dir, const fs::path& fap,
                                      const std::string& names,
                                      const std::string& extra = "--speed 4") {
    OscDump dump(dir / ("dump_" + names + ".txt"));
    const auto r = fap::testing::run_command(bridge() + " --fap " + fap.string() + " --vmc-port " +
                                             std::to_string(dump.port()) + " --names " + names +
                                             " " + extra);
    EXPECT_EQ(r.status, 0) << r.output;
    return dump.stop();
}

inline fs::path write_fap(const fs::path& path, const std::vector<fap::FapFrame>& frames) {
    fap::FapAnimation a;
    a.fps = 25;
    a.frames = frames;
    for (std::size_t i = 0; i < a.frames.size(); ++i) {
        a.frames[i].frame_number = static_cast<std::uint32_t>(i);
    }
    fap::write_fap_file(path, a);
    return path;
}

// `file` sent as `set`, recorded by oscdump, replayed by oscsendfile at `speed` into the bridge's
// --from-vmc: per carried FAP that moves in the file (and the head's 48-50), Pearson's r between
// what the names carry of it (fap::avatar::carried_part) and what came back.
inline std::vector<std::pair<int, double>> round_trip(const fs::path& dir, const fs::path& file,
                                                      NameSet set, const std::string& speed) {
    const auto anim = fap::read_fap_file(file);
    const std::string name(fap::avatar::to_string(set));
    (void)send_file(dir, file, name, "--speed " + speed);
    // oscsendfile 0.31 cannot send a message without arguments (it reuses the previous line's
    // type tags and stops): give Apply one, which VMC receivers ignore.
    const fs::path dump = dir / ("dump_" + name + ".txt");
    const fs::path replay = dir / ("replay_" + name + ".txt");
    EXPECT_EQ(
            fap::testing::run_command("sed 's|/VMC/Ext/Blend/Apply *$|/VMC/Ext/Blend/Apply i 0|' " +
                                      dump.string() + " > " + replay.string())
                    .status,
            0);
    const int port = free_udp_port();
    const fs::path back = dir / ("back_" + name + ".fap");
    auto in = std::async(std::launch::async, [&] {
        return fap::testing::run_command(bridge() + " --from-vmc " + std::to_string(port) +
                                         " --fap-out " + back.string() + " --max-frames " +
                                         std::to_string(anim.frames.size()) + " --duration 60");
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const auto sent = fap::testing::run_command("oscsendfile 127.0.0.1 " + std::to_string(port) +
                                                " " + replay.string() + " " + speed);
    EXPECT_EQ(sent.status, 0) << sent.output;
    const auto r = in.get();
    EXPECT_EQ(r.status, 0) << r.output;
    std::vector<std::pair<int, double>> out;
    if (r.status != 0) {
        return out;
    }
    const auto got = fap::read_fap_file(back);
    EXPECT_EQ(got.frames.size(), anim.frames.size()) << name << ": every frame came back";
    auto carried = fap::avatar::carried_faps(set);
    for (const int head : {48, 49, 50}) {
        carried.push_back({head, true, true});  // the Head bone
    }
    for (const auto& c : carried) {
        std::vector<double> x, y;
        for (std::size_t i = 0; i < std::min(got.frames.size(), anim.frames.size()); ++i) {
            // A FAP the file does not send in a frame (a closed eye's gaze) carries nothing there:
            // the receiver holds its last value.
            if (!anim.frames[i].has(c.fap)) {
                continue;
            }
            x.push_back(fap::avatar::carried_part(c, anim.frames[i]));
            y.push_back(got.frames[i].value(c.fap));
        }
        if (x.empty() ||
            *std::min_element(x.begin(), x.end()) == *std::max_element(x.begin(), x.end())) {
            continue;  // not moved in the file
        }
        out.emplace_back(c.fap, pearson(x, y));
    }
    return out;
}

}  // namespace fap::testing::bridge
