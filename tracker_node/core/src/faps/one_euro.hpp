// SPDX-License-Identifier: MIT
// The one-euro filter's smoothing factor (Casiez et al. 2012), shared by FapSmoother and the
// head-pose angles.
#pragma once

#include <numbers>

namespace tracker::detail {

/// Exponential smoothing factor of a low-pass at `cutoff` for a sample step `dt` (the same
/// units: Hz and s, or cycles per frame and frames).
inline double one_euro_alpha(double cutoff, double dt) {
    const double tau = 1.0 / (2.0 * std::numbers::pi * cutoff);
    return 1.0 / (1.0 + tau / dt);
}

}  // namespace tracker::detail
