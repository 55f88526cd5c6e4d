// SPDX-License-Identifier: MIT
// SIGINT / SIGTERM as a request to stop: the node's loop ends after its frame and commits its
// outputs.
#pragma once

#include <signal.h>

namespace fap::program {

/// While one lives, the first SIGINT or SIGTERM sets stop_requested() instead of killing the
/// process (a camera or a live stream has no end otherwise); a second one kills it as usual.
/// The destructor puts the previous handlers back. One at a time per process.
class StopOnSignals {
public:
    /// Clears an earlier request and installs the handlers.
    StopOnSignals();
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

}  // namespace fap::program
