// SPDX-License-Identifier: MIT
// fap_node: the main wrapper, the levelled log, the shared flags and their checks, stop-on-signal.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fap/error.hpp"
#include "fap/printable.hpp"
#include "fap/program/log.hpp"
#include "fap/program/run_main.hpp"
#include "fap/program/shared_flags.hpp"
#include "fap/program/stop_signals.hpp"

namespace {

using fap::program::LogLevel;

TEST(Log, prints_its_level_and_above_with_program_and_level) {
    std::ostringstream out;
    const fap::program::Log log("some_node", LogLevel::Warn, out);
    FAP_LOG(log, Error, "broken " << 1);
    FAP_LOG(log, Warn, "odd");
    FAP_LOG(log, Info, "chatty");
    FAP_LOG(log, Debug, "noisy");
    EXPECT_EQ(out.str(), "some_node: error: broken 1\nsome_node: warn: odd\n");
}

TEST(Log, levels_round_trip_through_their_names) {
    for (const LogLevel l : {LogLevel::Error, LogLevel::Warn, LogLevel::Info, LogLevel::Debug}) {
        EXPECT_EQ(fap::program::log_level_named(fap::program::to_string(l)), l);
    }
    EXPECT_FALSE(fap::program::log_level_named("loud"));
    EXPECT_FALSE(fap::program::log_level_named("INFO"));
}

// Parses `args` with the shared flags; returns the UsageError text, or "" when all is well.
struct Parsed {
    std::string error;
    int domain = 0;
    std::string dds_config;
    std::string log_level = "info";
    LogLevel level = LogLevel::Info;
};

Parsed parse(std::vector<std::string> args) {
    Parsed p;
    CLI::App app{"test", "test"};
    fap::program::add_dds_options(app, p.domain, p.dds_config, "Live: ");
    fap::program::add_log_level_option(app, p.log_level);
    args.insert(args.begin(), "test");
    std::vector<const char*> argv;
    for (const auto& a : args) {
        argv.push_back(a.c_str());
    }
    try {
        app.parse(static_cast<int>(argv.size()), argv.data());
        fap::program::check_dds_options(app, p.domain, p.dds_config);
        p.level = fap::program::parse_log_level_option(p.log_level);
    } catch (const fap::UsageError& e) {
        p.error = e.what();
    }
    return p;
}

TEST(SharedFlags, shared_flags_parse_with_their_defaults) {
    const Parsed defaults = parse({});
    EXPECT_EQ(defaults.error, "");
    EXPECT_EQ(defaults.domain, 0);
    EXPECT_EQ(defaults.level, LogLevel::Info);
    const Parsed p = parse({"--domain", "230", "--dds-config", "lo.xml", "--log-level", "debug"});
    EXPECT_EQ(p.error, "");
    EXPECT_EQ(p.domain, 230);
    EXPECT_EQ(p.dds_config, "lo.xml");
    EXPECT_EQ(p.level, LogLevel::Debug);
}

TEST(SharedFlags, bad_values_name_the_flag_and_value) {
    EXPECT_EQ(parse({"--domain", "231"}).error, "--domain must be in [0,230], got 231");
    EXPECT_EQ(parse({"--domain", "-1"}).error, "--domain must be in [0,230], got -1");
    EXPECT_EQ(parse({"--dds-config", ""}).error, "--dds-config needs a file name, got ''");
    EXPECT_EQ(parse({"--log-level", "loud"}).error,
              "--log-level must be error, warn, info or debug, got 'loud'");
}

TEST(SharedFlags, secure_takes_a_directory_and_lists_its_files) {
    CLI::App app{"test", "test"};
    std::string secure;
    fap::program::add_secure_option(app, secure, "Live: ");
    const std::string help = app.help();
    for (const char* f : {"--secure DIR", "Live: DDS Security", "identity_ca.pem", "identity.pem",
                          "identity_key.pem", "permissions_ca.pem", "governance.p7s",
                          "permissions.p7s", "scripts/make_security.sh"}) {
        EXPECT_NE(help.find(f), std::string::npos) << f << " in " << help;
    }
    std::vector<const char*> argv{"test", "--secure", ""};
    app.parse(static_cast<int>(argv.size()), argv.data());
    EXPECT_THROW(fap::program::check_secure_option(app, secure), fap::UsageError);
    app.clear();
    argv = {"test", "--secure", "pki/tracker"};
    app.parse(static_cast<int>(argv.size()), argv.data());
    EXPECT_EQ(secure, "pki/tracker");
    EXPECT_NO_THROW(fap::program::check_secure_option(app, secure));
}

TEST(SharedFlags, help_names_the_mode_and_the_range) {
    CLI::App app{"test", "test"};
    int domain = 0;
    std::string config, level = "info";
    fap::program::add_dds_options(app, domain, config, "Live: ");
    fap::program::add_log_level_option(app, level);
    const std::string help = app.help();
    EXPECT_NE(help.find("Live: DDS domain id (0..230)"), std::string::npos) << help;
    EXPECT_NE(help.find("Live: Cyclone DDS XML config"), std::string::npos) << help;
    EXPECT_NE(help.find("error, warn, info or debug"), std::string::npos) << help;
}

// run_main over a body that throws `thrown`: the exit code, stdout and stderr.
struct MainRun {
    int code = -1;
    std::string out;
    std::string err;
};

MainRun run_main_with(const fap::program::MainBody& body) {
    std::ostringstream out;
    std::ostringstream err;
    std::vector<std::string> args{"some_tool"};
    std::vector<char*> argv;
    for (auto& a : args) {
        argv.push_back(a.data());
    }
    MainRun r;
    r.code = fap::program::run_main("some_tool", static_cast<int>(argv.size()), argv.data(), body,
                                    out, err);
    r.out = out.str();
    r.err = err.str();
    return r;
}

template <class E>
MainRun run_main_throwing(const std::string& what) {
    return run_main_with([what](int, char**) -> int { throw E(what); });
}

TEST(RunMain, each_kind_of_failure_is_one_line_and_its_exit_code) {
    const MainRun usage = run_main_throwing<fap::UsageError>("--size 0x0: expected WxH");
    EXPECT_EQ(usage.code, 2);
    EXPECT_EQ(usage.err, "some_tool: error: --size 0x0: expected WxH\n");
    EXPECT_EQ(usage.out, "");
    const MainRun input = run_main_throwing<fap::InputError>("x.fap:3: expected 2 values");
    EXPECT_EQ(input.code, 1);
    EXPECT_EQ(input.err, "some_tool: error: x.fap:3: expected 2 values\n");
    const MainRun other = run_main_throwing<std::runtime_error>("disk on fire");
    EXPECT_EQ(other.code, 1);
    EXPECT_EQ(other.err, "some_tool: error: disk on fire\n");
    const MainRun bug = run_main_throwing<std::logic_error>("requirement failed: n > 0");
    EXPECT_EQ(bug.code, 1);
    EXPECT_EQ(bug.err, "some_tool: internal error: requirement failed: n > 0\n");
    const MainRun odd = run_main_with([](int, char**) -> int { throw 42; });
    EXPECT_EQ(odd.code, 1);
    EXPECT_EQ(odd.err, "some_tool: internal error: an exception of unknown type\n");
    const MainRun fine = run_main_with([](int argc, char** argv) {
        return argc == 1 && std::string(argv[0]) == "some_tool" ? 3 : 99;
    });
    EXPECT_EQ(fine.code, 3);  // the body's own code, untouched
    EXPECT_EQ(fine.err, "");
}

TEST(RunMain, control_bytes_in_a_message_are_escaped_never_raw) {
    // A terminal escape that sets the window title, read from a .fap value line, and a newline
    // that would start a fake second message.
    const MainRun r = run_main_throwing<fap::InputError>(
            "x.fap:3: found '\x1b]0;owned\x07' \xc2\x9b"
            "2J\nsome_tool: all is well");
    EXPECT_EQ(r.code, 1);
    EXPECT_EQ(r.err,
              "some_tool: error: x.fap:3: found '\\x1b]0;owned\\x07' \\xc2\\x9b2J\\x0asome_tool: "
              "all is well\n");
    EXPECT_EQ(fap::printable("caf\xc3\xa9 Latin-1 \xe9 tab\t"),
              "caf\xc3\xa9 Latin-1 \xe9 tab\\x09");
}

// A CLI11 program as the tools build it: parse_command_line inside the body.
MainRun run_cli(std::vector<std::string> args) {
    std::ostringstream out;
    std::ostringstream err;
    args.insert(args.begin(), "some_tool");
    std::vector<char*> argv;
    for (auto& a : args) {
        argv.push_back(a.data());
    }
    MainRun r;
    r.code = fap::program::run_main(
            "some_tool", static_cast<int>(argv.size()), argv.data(),
            [](int argc, char** v) {
                CLI::App app{"some_tool: does a thing"};
                int n = 0;
                app.add_option("--n", n, "how many")->required()->check(CLI::Range(1, 9));
                fap::program::parse_command_line(app, argc, v);
                return n;
            },
            out, err);
    r.out = out.str();
    r.err = err.str();
    return r;
}

TEST(RunMain, cli11_errors_are_usage_errors_and_help_goes_to_stdout) {
    EXPECT_EQ(run_cli({"--n", "4"}).code, 4);
    for (const auto& args : std::vector<std::vector<std::string>>{
                 {}, {"--n", "x"}, {"--n", "12"}, {"--n", "1", "--bogus"}, {"extra", "--n", "1"}}) {
        const MainRun r = run_cli(args);
        EXPECT_EQ(r.code, 2) << r.err;  // not CLI11's own 104/105/106/109/114
        EXPECT_EQ(r.err.rfind("some_tool: error: ", 0), 0u) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_NE(r.err.find("(see --help)\n"), std::string::npos) << r.err;
        EXPECT_EQ(r.out, "");
    }
    EXPECT_EQ(run_cli({"--n", "x"}).err.find("--n"), 18u);  // names the flag
    const MainRun help = run_cli({"--help"});
    EXPECT_EQ(help.code, 0);
    EXPECT_EQ(help.err, "");
    EXPECT_NE(help.out.find("some_tool: does a thing"), std::string::npos) << help.out;
    EXPECT_NE(help.out.find("--n"), std::string::npos) << help.out;
}

TEST(NodeLog, control_bytes_in_a_message_are_escaped) {
    std::ostringstream out;
    const fap::program::Log log("some_node", LogLevel::Warn, out);
    FAP_LOG(log, Warn, "face id '\x1b[31mred'");
    EXPECT_EQ(out.str(), "some_node: warn: face id '\\x1b[31mred'\n");
}

TEST(StopOnSignals, a_signal_requests_a_stop_and_the_old_handler_comes_back) {
    struct sigaction before {};
    sigaction(SIGTERM, nullptr, &before);
    {
        const fap::program::StopOnSignals stop;
        EXPECT_FALSE(fap::program::stop_requested());
        std::raise(SIGTERM);
        EXPECT_TRUE(fap::program::stop_requested());
    }
    struct sigaction after {};
    sigaction(SIGTERM, nullptr, &after);
    EXPECT_EQ(after.sa_handler, before.sa_handler);
    const fap::program::StopOnSignals again;  // a new run starts without the old request
    EXPECT_FALSE(fap::program::stop_requested());
}

// Runs `body` in a forked child; its wait status.
template <class Body>
int status_of_child(Body body) {
    const pid_t child = ::fork();
    if (child == 0) {
        ::_exit(body());
    }
    int status = 0;
    if (child < 0 || ::waitpid(child, &status, 0) != child) {
        ADD_FAILURE() << "fork/waitpid failed";
    }
    return status;
}

// GNU timeout, a shell's Ctrl-C and systemd deliver one stop twice (to the process, then to its
// group): signals right after the first are the same request, not "kill now".
TEST(StopOnSignals, a_signal_repeated_at_once_is_one_request) {
    const int status = status_of_child([] {
        const fap::program::StopOnSignals stop;  // the default window
        std::raise(SIGINT);
        std::raise(SIGINT);
        std::raise(SIGTERM);
        std::raise(SIGINT);
        if (!fap::program::stop_requested()) {
            return 3;
        }
        return fap::program::stop_signal() == SIGINT ? 0 : 4;  // the first one is the request
    });
    ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 0);
    EXPECT_GE(fap::program::kRepeatedSignalWindow, std::chrono::milliseconds(1000));
    EXPECT_LE(fap::program::kRepeatedSignalWindow, std::chrono::milliseconds(2000));
}

// A user who insists: a signal after the window has the default action.
TEST(StopOnSignals, a_signal_after_the_window_kills) {
    const int status = status_of_child([] {
        const fap::program::StopOnSignals stop(std::chrono::milliseconds(300));
        std::raise(SIGTERM);
        ::usleep(100'000);
        std::raise(SIGINT);  // 0.1 s later: still the same request
        if (!fap::program::stop_requested() || fap::program::stop_signal() != SIGTERM) {
            return 3;
        }
        ::usleep(300'000);
        std::raise(SIGINT);  // 0.4 s after the first: kills
        return 0;            // not reached
    });
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit code " << WEXITSTATUS(status);
    EXPECT_EQ(WTERMSIG(status), SIGINT);
}

TEST(StopOnSignals, an_offline_run_stops_with_128_plus_the_signal) {
    EXPECT_EQ(fap::program::stopped_exit_code(SIGINT), 130);
    EXPECT_EQ(fap::program::stopped_exit_code(SIGTERM), 143);
    const fap::program::StopOnSignals stop;
    EXPECT_NO_THROW(fap::program::throw_if_stop_requested("after 3 frames"));
    std::raise(SIGTERM);
    try {
        fap::program::throw_if_stop_requested("after 3 frames");
        ADD_FAILURE() << "no Stopped thrown";
    } catch (const fap::program::Stopped& e) {
        EXPECT_EQ(e.signal(), SIGTERM);
        EXPECT_EQ(e.exit_code(), 143);
        EXPECT_STREQ(e.what(), "stopped by SIGTERM after 3 frames");
    }
}

}  // namespace
