// SPDX-License-Identifier: MIT
// StopOnSignals: lock-free state set from the signal handler, polled by the node's loop.
#include "fap/program/stop_signals.hpp"

#include <time.h>

#include <atomic>
#include <cerrno>
#include <cstdint>

#include "fap/error.hpp"

namespace fap::program {
namespace {

std::atomic<int> g_stop_signal{0};         // the first signal, 0 before any
std::atomic<std::int64_t> g_first_ns{0};   // CLOCK_MONOTONIC when it came
std::atomic<std::int64_t> g_window_ns{0};  // later ones within this of it are ignored
std::atomic<bool> g_installed{false};
static_assert(std::atomic<int>::is_always_lock_free, "set from a signal handler");
static_assert(std::atomic<std::int64_t>::is_always_lock_free, "set from a signal handler");

std::int64_t monotonic_ns() {
    timespec now{};
    ::clock_gettime(CLOCK_MONOTONIC, &now);  // async-signal-safe (POSIX.1-2008)
    return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

// Only async-signal-safe calls: clock_gettime, sigaction, raise. SIGINT and SIGTERM are both
// blocked while it runs (sa_mask), so two signals never interleave in here.
extern "C" void on_stop_signal(int signal) {
    const int saved_errno = errno;
    const std::int64_t now = monotonic_ns();
    int none = 0;
    if (g_stop_signal.compare_exchange_strong(none, signal)) {
        g_first_ns.store(now);
    } else if (now - g_first_ns.load() >= g_window_ns.load()) {
        // Asked again, well after the first request: the default action, i.e. die of it. The
        // raised signal is blocked until this handler returns, and then kills.
        struct sigaction fatal {};
        fatal.sa_handler = SIG_DFL;
        sigemptyset(&fatal.sa_mask);
        ::sigaction(signal, &fatal, nullptr);
        ::raise(signal);
    }
    errno = saved_errno;
}

}  // namespace

StopOnSignals::StopOnSignals(std::chrono::milliseconds repeat_window) {
    FAP_REQUIRE(!g_installed.exchange(true), "one StopOnSignals at a time");
    FAP_REQUIRE(repeat_window.count() >= 0, "repeat_window " << repeat_window.count() << " ms");
    g_stop_signal.store(0);
    g_first_ns.store(0);
    g_window_ns.store(std::chrono::nanoseconds(repeat_window).count());
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    sigaddset(&action.sa_mask, SIGINT);
    sigaddset(&action.sa_mask, SIGTERM);
    action.sa_flags = 0;  // no SA_RESTART: a blocking read or wait returns, and the loop sees it
    ::sigaction(SIGINT, &action, &previous_int_);
    ::sigaction(SIGTERM, &action, &previous_term_);
}

StopOnSignals::~StopOnSignals() {
    ::sigaction(SIGINT, &previous_int_, nullptr);
    ::sigaction(SIGTERM, &previous_term_, nullptr);
    g_installed.store(false);
}

bool stop_requested() { return g_stop_signal.load() != 0; }

int stop_signal() { return g_stop_signal.load(); }

std::string signal_name(int signal) {
    switch (signal) {
        case SIGINT:
            return "SIGINT";
        case SIGTERM:
            return "SIGTERM";
        default:
            return "signal " + std::to_string(signal);
    }
}

int stopped_exit_code(int signal) { return 128 + signal; }

Stopped::Stopped(int signal, const std::string& what)
    : std::runtime_error("stopped by " + signal_name(signal) + (what.empty() ? "" : " ") + what),
      signal_(signal) {}

void throw_if_stop_requested(const std::string& what) {
    if (const int signal = stop_signal(); signal != 0) {
        throw Stopped(signal, what);
    }
}

}  // namespace fap::program
