// SPDX-License-Identifier: MIT
// SIGINT / SIGTERM as a request to stop: a live loop ends after its frame and commits its
// outputs; an offline run (a render, a conversion) stops and removes its partial outputs.
#pragma once

#include <signal.h>

#include <chrono>
#include <stdexcept>
#include <string>

namespace fap::program {

/// Signals that follow the first one closer than this are the same user action delivered again,
/// not "kill now": GNU timeout sends its signal to the program and then to the program's process
/// group, so the program gets it twice; a shell's Ctrl-C and systemd do the same.
inline constexpr std::chrono::milliseconds kRepeatedSignalWindow{2000};

/// While one lives, the first SIGINT or SIGTERM sets stop_requested() instead of killing the
/// process (a camera or a live stream has no end otherwise). Further SIGINT/SIGTERM within
/// `repeat_window` of the first are ignored; one that comes later (a user who insists) has the
/// default action: it kills. The destructor puts the previous handlers back. One at a time per
/// process.
class StopOnSignals {
public:
    /// Clears an earlier request and installs the handlers.
    explicit StopOnSignals(std::chrono::milliseconds repeat_window = kRepeatedSignalWindow);
    ~StopOnSignals();
    StopOnSignals(const StopOnSignals&) = delete;
    StopOnSignals& operator=(const StopOnSignals&) = delete;

private:
    struct sigaction previous_int_ {};
    struct sigaction previous_term_ {};
};

/// True once SIGINT or SIGTERM arrived while a StopOnSignals lived. Async-signal-safe to set,
/// cheap to poll once per frame.
[[nodiscard]] bool stop_requested();

/// The first signal that requested the stop (SIGINT or SIGTERM), 0 when none did.
[[nodiscard]] int stop_signal();

/// "SIGINT", "SIGTERM", or "signal N".
[[nodiscard]] std::string signal_name(int signal);

/// The exit status of a run that a stop request cut short: 128 + the signal (130 for SIGINT,
/// 143 for SIGTERM), as a shell reports a process the signal killed.
[[nodiscard]] int stopped_exit_code(int signal);

/// Thrown by an offline run (one whose outputs would be incomplete) when a stop was requested:
/// not an error of the input, so no InputError. Unwinding removes the run's partial outputs;
/// the program's main prints what() and exits with exit_code().
class Stopped : public std::runtime_error {
public:
    /// `what`: what the run had done, e.g. "after 37 of 150 frames".
    Stopped(int signal, const std::string& what);
    [[nodiscard]] int signal() const { return signal_; }
    [[nodiscard]] int exit_code() const { return stopped_exit_code(signal_); }

private:
    int signal_;
};

/// Throws Stopped (with `what`, e.g. "after 37 of 150 frames") when a stop was requested.
void throw_if_stop_requested(const std::string& what);

}  // namespace fap::program
