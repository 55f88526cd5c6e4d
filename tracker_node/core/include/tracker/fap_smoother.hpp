// SPDX-License-Identifier: MIT
// FapSmoother: one-euro filtering of a FAP stream, which removes jitter without lagging fast
// motion.
#pragma once

#include <array>
#include <vector>

#include "fap/fap_frame.hpp"
#include "fap/fap_table.hpp"

namespace tracker {

/// One-euro filter settings (Casiez et al., CHI 2012). The cutoff is min_cutoff_hz while a FAP
/// rests and rises by beta Hz per (FAP range / s) of its speed, so a fast jaw drop passes unlagged.
struct FapSmootherOptions {
    double min_cutoff_hz = 3.0;  ///< > 0; lower = smoother at rest, more lag on slow motion
    double beta = 4.0;           ///< >= 0; cutoff gain per (max_abs_value / s) of speed
    double d_cutoff_hz = 2.0;    ///< > 0; cutoff of the speed estimate
    /// FAPs passed through as they are: the head angles 48-50, which the head-pose estimator
    /// already smooths with a filter of their own (a second one only added 1-2 frames of lag).
    std::vector<int> passthrough = {48, 49, 50};
};

/// Filters each masked FAP of consecutive frames on its own. A FAP that was unmasked, or a gap
/// of more than 1 s, restarts its filter at the raw value; call reset() on a Lost frame, so a
/// return to neutral is not smoothed into a slow glide. Values stay within each FAP's legal range.
class FapSmoother {
public:
    /// Throws fap::UsageError when an option is out of range (a passthrough FAP not in 1..68).
    explicit FapSmoother(const FapSmootherOptions& options = {});

    /// Filters `f` in place. `dt_s` is the time since the previous frame (> 0, seconds).
    void apply(fap::FapFrame& f, double dt_s);
    /// Forgets the history (the next frame passes unfiltered).
    void reset();

private:
    struct State {
        bool valid = false;
        double x = 0;   // filtered value
        double dx = 0;  // filtered speed, units per second
    };
    FapSmootherOptions opt_;
    std::array<bool, fap::kNumFaps> passthrough_{};  // by FAP number - 1
    std::array<State, fap::kNumFaps> state_{};
};

}  // namespace tracker
