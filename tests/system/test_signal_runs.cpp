// SPDX-License-Identifier: MIT
// The programs stopped by SIGINT/SIGTERM as supervisors deliver them: GNU timeout sends its
// signal to the program and then to the program's process group, so each stop arrives twice.
// Four ways, in turn: `timeout -s INT T cmd`, `timeout 60 cmd & kill -INT $!` (timeout relays
// it), `timeout T cmd` (SIGTERM), and SIGINT twice 0.05 s apart (a relay that lags). A live run
// (tracker_node, player_node --live) stopped commits its outputs, complete, and exits 0; an offline
// run (player_node --fap, side_by_side, fap_tool) stopped half way writes nothing and exits 128 +
// the signal. No `.partial-` file is ever left. FAP_SIGNAL_RUNS=N sets the runs per program
// (default 5); FAP_SIGNAL_BIN_DIR=DIR runs the programs found there instead of this build's (to see
// an older build fail).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <thread>
#include <vector>

#include "dds_domain.hpp"
#include "fap/fap_file.hpp"
#include "run_command.hpp"

namespace {
namespace fs = std::filesystem;
using fap::testing::run_command;

int runs_per_program() {
    const char* n = std::getenv("FAP_SIGNAL_RUNS");
    return n != nullptr && std::atoi(n) > 0 ? std::atoi(n) : 5;
}

std::string program(const std::string& name, const char* built) {
    const char* dir = std::getenv("FAP_SIGNAL_BIN_DIR");
    return dir != nullptr && *dir != '\0' ? (fs::path(dir) / name).string() : std::string(built);
}

// 'text' for sh, whatever it holds.
std::string quoted(const std::string& text) {
    std::string q = "'";
    for (const char c : text) {
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    }
    return q + "'";
}

std::string join(const std::vector<std::string>& args) {
    std::string line;
    for (const auto& a : args) {
        line += (line.empty() ? "" : " ") + quoted(a);
    }
    return line;
}

const fs::path kLoopback = fs::path(FAP_TEST_DATA) / "cyclonedds_loopback.xml";
const fs::path kFranck = fs::path(FAP_SHARED_DATA) / "video" / "franck.webm";

class TempDir {
public:
    TempDir() {
        path_ = fs::temp_directory_path() /
                ("fapcast_signals_" + std::to_string(::getpid()) + "_" + std::to_string(count_++));
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~TempDir() { fs::remove_all(path_); }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    [[nodiscard]] const fs::path& path() const { return path_; }
    fs::path operator/(const std::string& name) const { return path_ / name; }

private:
    static inline int count_ = 0;
    fs::path path_;
};

std::vector<std::string> partial_files(const fs::path& dir) {
    std::vector<std::string> found;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        if (e.path().filename().string().find(".partial-") != std::string::npos) {
            found.push_back(e.path().filename().string());
        }
    }
    return found;
}

std::string text_of(const fs::path& path) {
    std::ifstream in(path);
    return {std::istreambuf_iterator<char>(in), {}};
}

// How a run is stopped; each delivers the signal twice. timeout's two come microseconds apart,
// and the kernel often merges them into one; a relay that lags (SlowRelay: the two 0.05 s apart)
// shows a kill every time unless the second is taken as the same request.
enum class Stop { TimeoutInt, RelayedInt, TimeoutTerm, SlowRelay };
constexpr Stop kStops[] = {Stop::TimeoutInt, Stop::RelayedInt, Stop::TimeoutTerm, Stop::SlowRelay};

const char* describe(Stop s) {
    switch (s) {
        case Stop::TimeoutInt:
            return "timeout -s INT";
        case Stop::RelayedInt:
            return "timeout 60 cmd & kill -INT";
        case Stop::TimeoutTerm:
            return "timeout (TERM)";
        case Stop::SlowRelay:
            return "kill -INT twice, 0.05 s apart";
    }
    return "";
}

bool relayed(Stop s) { return s == Stop::RelayedInt || s == Stop::SlowRelay; }

int signal_of(Stop s) { return s == Stop::TimeoutTerm ? SIGTERM : SIGINT; }

// A shell test that is true once a .partial- file is in `dir` (the run writes its outputs).
std::string partial_in(const fs::path& dir) {
    return "ls " + quoted(dir.string()) + " | grep -q '[.]partial-'";
}

// A shell test that is true once `log` holds `text`.
std::string logged(const fs::path& log, const std::string& text) {
    return "grep -q " + quoted(text) + " " + quoted(log.string());
}

// Runs `args` with its output in `log`, stopped the `how` way: `timeout` fires after `after_s`;
// the relayed SIGINTs go `after_s` after the shell test `ready` holds (the run has started, at
// most 30 s). The exit status the shell saw (timeout passes the program's on).
int run_stopped(const std::vector<std::string>& args, Stop how, double after_s,
                const std::string& ready, const fs::path& log) {
    const std::string cmd = join(args) + " >" + quoted(log.string()) + " 2>&1";
    const std::string t = std::to_string(after_s);
    std::string line;
    switch (how) {
        case Stop::TimeoutInt:
            line = "timeout --preserve-status -s INT " + t + " " + cmd;
            break;
        case Stop::TimeoutTerm:
            line = "timeout --preserve-status " + t + " " + cmd;
            break;
        case Stop::RelayedInt:
        case Stop::SlowRelay: {
            const std::string started = "i=0; while [ $i -lt 600 ] && ! " + ready +
                                        "; do sleep 0.05; i=$((i+1)); done; sleep " + t + "; ";
            line = how == Stop::RelayedInt
                           ? "timeout 60 " + cmd + " & p=$!; " + started + "kill -INT $p; wait $p"
                           // exec: $! is the program itself, not a subshell
                           : "exec " + cmd + " & p=$!; " + started +
                                     "kill -INT $p; sleep 0.05; kill -INT $p; wait $p";
            break;
        }
    }
    return run_command(line).status;
}

// Starts `argv` with its output to /dev/null; its pid.
pid_t spawn_quiet(const std::vector<std::string>& argv) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        std::freopen("/dev/null", "w", stdout);
        std::freopen("/dev/null", "w", stderr);
        std::vector<char*> a;
        for (const auto& s : argv) {
            a.push_back(const_cast<char*>(s.c_str()));
        }
        a.push_back(nullptr);
        ::execv(a[0], a.data());
        ::_exit(127);
    }
    return pid;
}

long long video_frames(const fs::path& path) {
    cv::VideoCapture cap(path.string());
    if (!cap.isOpened()) {
        return -1;
    }
    long long n = 0;
    for (cv::Mat f; cap.read(f);) {
        ++n;
    }
    return n;
}

// Runs `one_run(how)` runs_per_program() times, the four ways in turn, and reports how many
// runs passed every check (an ASSERT ends only its run).
template <class OneRun>
void count_runs(const char* program, OneRun one_run) {
    const auto* result = ::testing::UnitTest::GetInstance()->current_test_info()->result();
    int good = 0;
    const int n = runs_per_program();
    for (int i = 0; i < n; ++i) {
        const Stop how = kStops[i % 4];
        SCOPED_TRACE(std::string("run ") + std::to_string(i) + ", " + describe(how));
        const int failures_before = result->total_part_count();
        one_run(how);
        good += result->total_part_count() == failures_before ? 1 : 0;
    }
    std::cout << program << ": " << good << " of " << n << " stopped runs as documented\n";
    ::testing::Test::RecordProperty(program, std::to_string(good) + "/" + std::to_string(n));
}

TEST(SignalRuns, tracker_publishing_commits_its_outputs_when_stopped) {
    if (!fs::exists(kFranck)) {
        GTEST_SKIP() << "no " << kFranck;
    }
    const std::string tracker = program("tracker_node", TRACKER_NODE_PATH);
    count_runs("tracker_node", [&](Stop how) {
        TempDir dir;
        const int rc = run_stopped(
                {tracker, "--input", kFranck.string(), "--auto-init", "--realtime", "--publish",
                 "--domain", fap::testing::test_domain_arg(), "--dds-config", kLoopback.string(),
                 "--face-id", "signals-" + std::to_string(::getpid()), "--stats-json",
                 (dir / "t.json").string(), "--fap-out", (dir / "t.fap").string()},
                how, relayed(how) ? 1.0 : 3.5, logged(dir / "log.txt", "DDS domain"),
                dir / "log.txt");
        const std::string log = text_of(dir / "log.txt");
        EXPECT_EQ(rc, 0) << log;
        EXPECT_EQ(partial_files(dir.path()), std::vector<std::string>{}) << log;
        const auto stats = nlohmann::json::parse(text_of(dir / "t.json"), nullptr, false);
        ASSERT_TRUE(stats.is_object()) << text_of(dir / "t.json") << log;
        EXPECT_GT(stats.value("frames", 0), 0) << stats.dump();
        EXPECT_EQ(stats.value("frames_published", -1), stats.value("frames", -2)) << stats.dump();
        EXPECT_NE(log.find("stopped by a signal"), std::string::npos) << log;
        ASSERT_TRUE(fs::exists(dir / "t.fap")) << log;
        EXPECT_EQ(static_cast<long long>(fap::read_fap_file(dir / "t.fap").frames.size()),
                  stats.value("frames", -1LL));
    });
}

TEST(SignalRuns, live_player_commits_its_outputs_when_stopped) {
    const std::string player = program("player_node", FAP_PLAYER_NODE);
    const std::string face = "signals-live-" + std::to_string(::getpid());
    const std::string domain = fap::testing::test_domain_arg();
    const pid_t publisher =
            spawn_quiet({FAP_TRANSPORT_PEER, "publish", "--domain", domain, "--dds-config",
                         kLoopback.string(), "--face", face, "--frames", "0", "--period-ms", "40"});
    ASSERT_GT(publisher, 0);
    count_runs("player_node --live", [&](Stop how) {
        TempDir dir;
        const int rc = run_stopped({player,         "--live",
                                    "--face-id",    face,
                                    "--domain",     domain,
                                    "--dds-config", kLoopback.string(),
                                    "--fps",        "25",
                                    "--size",       "64x48",
                                    "--msaa",       "0",
                                    "--out",        (dir / "v.mp4").string(),
                                    "--stats-json", (dir / "s.json").string(),
                                    "--frame-log",  (dir / "f.csv").string(),
                                    "--record-fap", (dir / "r.fap").string()},
                                   how, relayed(how) ? 1.0 : 3.0,
                                   logged(dir / "log.txt", "live on"), dir / "log.txt");
        const std::string log = text_of(dir / "log.txt");
        EXPECT_EQ(rc, 0) << log;
        EXPECT_EQ(partial_files(dir.path()), std::vector<std::string>{}) << log;
        const auto stats = nlohmann::json::parse(text_of(dir / "s.json"), nullptr, false);
        ASSERT_TRUE(stats.is_object()) << text_of(dir / "s.json") << log;
        const long long frames = stats.value("frames", 0LL);
        EXPECT_GT(frames, 0) << stats.dump();
        EXPECT_EQ(video_frames(dir / "v.mp4"), frames) << log;
        ASSERT_TRUE(fs::exists(dir / "r.fap")) << log;
        EXPECT_GT(fap::read_fap_file(dir / "r.fap").frames.size(), 0U) << log;
        std::size_t rows = 0;
        std::ifstream csv(dir / "f.csv");
        for (std::string row; std::getline(csv, row);) {
            ++rows;
        }
        EXPECT_EQ(static_cast<long long>(rows), frames + 1) << "a header and a row per frame";
    });
    ::kill(publisher, SIGKILL);
    ::waitpid(publisher, nullptr, 0);
}

// A long animation: the jaw and the brows moving, `frames` frames at 25 fps.
void write_long_fap(const fs::path& path, int frames) {
    fap::FapAnimation anim;
    for (int k = 0; k < frames; ++k) {
        fap::FapFrame f;
        f.frame_number = static_cast<std::uint32_t>(k);
        f.set(3, static_cast<std::int32_t>(400 + 400 * std::sin(k * 0.2)));
        f.set(31, static_cast<std::int32_t>(100 * std::sin(k * 0.1)));
        f.set(32, static_cast<std::int32_t>(100 * std::sin(k * 0.1)));
        anim.frames.push_back(f);
    }
    fap::write_fap_file(path, anim);
}

TEST(SignalRuns, offline_player_writes_nothing_when_stopped_half_way) {
    const std::string player = program("player_node", FAP_PLAYER_NODE);
    TempDir data;
    constexpr int kFrames = 20000;  // minutes of rendering: every run is stopped half way
    write_long_fap(data / "long.fap", kFrames);
    count_runs("player_node --fap", [&](Stop how) {
        TempDir dir;
        const int rc =
                run_stopped({player, "--fap", (data / "long.fap").string(), "--out",
                             (dir / "o.mp4").string(), "--stats-json", (dir / "o.json").string(),
                             "--size", "160x120", "--msaa", "0", "--no-progress"},
                            how, relayed(how) ? 0.5 : 2.0, partial_in(dir.path()), dir / "log.txt");
        const std::string log = text_of(dir / "log.txt");
        EXPECT_EQ(rc, 128 + signal_of(how)) << log;
        const std::string said = "player_node: stopped by " +
                                 std::string(how == Stop::TimeoutTerm ? "SIGTERM" : "SIGINT") +
                                 " after ";
        EXPECT_NE(log.find(said), std::string::npos) << log;
        EXPECT_NE(log.find("of " + std::to_string(kFrames) + " frames: nothing written"),
                  std::string::npos)
                << log;
        EXPECT_EQ(partial_files(dir.path()), std::vector<std::string>{}) << log;
        EXPECT_FALSE(fs::exists(dir / "o.mp4"));
        EXPECT_FALSE(fs::exists(dir / "o.json"));
    });
}

TEST(SignalRuns, side_by_side_writes_nothing_when_stopped_half_way) {
    if (!fs::exists(kFranck)) {
        GTEST_SKIP() << "no " << kFranck;
    }
    TempDir dir;
    const int rc = run_stopped({program("side_by_side", SIDE_BY_SIDE_PATH), kFranck.string(),
                                kFranck.string(), "--out", (dir / "sbs.mp4").string()},
                               Stop::RelayedInt, 0.5, partial_in(dir.path()), dir / "log.txt");
    const std::string log = text_of(dir / "log.txt");
    EXPECT_EQ(rc, 130) << log;
    EXPECT_NE(log.find("side_by_side: stopped by SIGINT after "), std::string::npos) << log;
    EXPECT_EQ(partial_files(dir.path()), std::vector<std::string>{}) << log;
    EXPECT_FALSE(fs::exists(dir / "sbs.mp4"));
}

// fap_tool's commands take a moment on a file; a slow input (here a FIFO whose writer pauses)
// lets a stop arrive before the output is written: then nothing is written.
TEST(SignalRuns, fap_tool_stopped_before_writing_writes_nothing) {
    TempDir dir;
    fap::FapAnimation anim;
    anim.frames.resize(50);
    for (std::size_t k = 0; k < anim.frames.size(); ++k) {
        anim.frames[k].frame_number = static_cast<std::uint32_t>(k);
        anim.frames[k].set(3, static_cast<std::int32_t>(10 * k));
    }
    const std::string text = fap::format_fap(anim);
    const fs::path fifo = dir / "in.fap";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    // Half the file, a pause past the stop, then the rest.
    const pid_t writer = ::fork();
    if (writer == 0) {
        std::ofstream out(fifo);
        out << text.substr(0, text.size() / 2) << std::flush;
        ::usleep(1'500'000);
        out << text.substr(text.size() / 2) << std::flush;
        ::_exit(0);
    }
    const int rc = run_stopped({program("fap_tool", FAP_TOOL_PATH), "encode", fifo.string(),
                                (dir / "out.fapc").string()},
                               Stop::TimeoutTerm, 0.7, partial_in(dir.path()), dir / "log.txt");
    ::kill(writer, SIGKILL);
    ::waitpid(writer, nullptr, 0);
    const std::string log = text_of(dir / "log.txt");
    EXPECT_EQ(rc, 143) << log;
    EXPECT_NE(log.find("fap_tool: stopped by SIGTERM before"), std::string::npos) << log;
    EXPECT_NE(log.find("nothing written"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(dir / "out.fapc"));
    EXPECT_EQ(partial_files(dir.path()), std::vector<std::string>{}) << log;
}

// kill -9 of a live player keeps the --frame-log rows it had written in the partial: each row
// goes to the file as it is logged.
TEST(SignalRuns, live_frame_log_is_on_disk_row_by_row) {
    TempDir dir;
    const std::string face = "signals-log-" + std::to_string(::getpid());
    const pid_t player = spawn_quiet(
            {program("player_node", FAP_PLAYER_NODE), "--live", "--face-id", face, "--domain",
             fap::testing::test_domain_arg(), "--dds-config", kLoopback.string(), "--fps", "25",
             "--size", "64x48", "--msaa", "0", "--out", (dir / "v.mp4").string(), "--frame-log",
             (dir / "f.csv").string()});
    ASSERT_GT(player, 0);
    // Wait for the log's partial, then for a second of frames (25 rows) at most 20 s.
    std::size_t rows = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    fs::path partial;
    while (rows < 26 && std::chrono::steady_clock::now() < deadline) {
        for (const auto& e : fs::directory_iterator(dir.path())) {
            const std::string name = e.path().filename().string();
            if (name.rfind("f.partial-", 0) == 0) {
                partial = e.path();
            }
        }
        if (!partial.empty()) {
            rows = 0;
            std::ifstream in(partial);
            for (std::string row; std::getline(in, row);) {
                ++rows;
            }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    const std::size_t seen = rows;
    ::kill(player, SIGKILL);
    ::waitpid(player, nullptr, 0);
    EXPECT_GE(seen, 26U) << "a header and 25 rows on disk while the player runs ("
                         << (partial.empty() ? "no partial" : partial.string()) << ")";
}

}  // namespace
