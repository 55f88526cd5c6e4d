// SPDX-License-Identifier: MIT
// StopOnSignals: a lock-free flag set from the signal handler, polled by the node's loop.
#include "fap/program/stop_signals.hpp"

#include <atomic>

#include "fap/error.hpp"

namespace fap::program {
namespace {

std::atomic<bool> g_stop_requested{false};
std::atomic<bool> g_installed{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void request_stop(int /*signal*/) { g_stop_requested.store(true); }

}  // namespace

StopOnSignals::StopOnSignals() {
    FAP_REQUIRE(!g_installed.exchange(true), "one StopOnSignals at a time");
    g_stop_requested.store(false);
    struct sigaction action {};
    action.sa_handler = request_stop;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;  // the second signal gets the default action: it kills
    sigaction(SIGINT, &action, &previous_int_);
    sigaction(SIGTERM, &action, &previous_term_);
}

StopOnSignals::~StopOnSignals() {
    sigaction(SIGINT, &previous_int_, nullptr);
    sigaction(SIGTERM, &previous_term_, nullptr);
    g_installed.store(false);
}

bool stop_requested() { return g_stop_requested.load(); }

}  // namespace fap::program
