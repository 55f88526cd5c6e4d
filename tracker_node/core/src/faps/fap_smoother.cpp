// SPDX-License-Identifier: MIT
// FapSmoother: per-FAP one-euro filter (adaptive low-pass: smooth at rest, no lag when moving).
#include "tracker/fap_smoother.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "fap/error.hpp"
#include "faps/one_euro.hpp"

namespace tracker {

using detail::one_euro_alpha;

FapSmoother::FapSmoother(const FapSmootherOptions& options) : opt_(options) {
    if (!(opt_.min_cutoff_hz > 0) || !(opt_.beta >= 0) || !(opt_.d_cutoff_hz > 0)) {
        throw fap::UsageError(
                "FapSmoother: min_cutoff_hz and d_cutoff_hz must be > 0 and beta >= 0, got " +
                std::to_string(opt_.min_cutoff_hz) + ", " + std::to_string(opt_.d_cutoff_hz) +
                " and " + std::to_string(opt_.beta));
    }
    for (const int n : opt_.passthrough) {
        if (n < 1 || n > fap::kNumFaps) {
            throw fap::UsageError("FapSmoother: passthrough FAP " + std::to_string(n) +
                                  " is not a FAP number (1.." + std::to_string(fap::kNumFaps) +
                                  ")");
        }
        passthrough_[static_cast<std::size_t>(n - 1)] = true;
    }
}

void FapSmoother::reset() { state_ = {}; }

void FapSmoother::apply(fap::FapFrame& f, double dt_s) {
    if (!(dt_s > 0) || dt_s > 1.0) {  // a pause or a bad clock: start again
        reset();
        dt_s = 1.0;
    }
    for (int n = 1; n <= fap::kNumFaps; ++n) {
        State& s = state_[static_cast<std::size_t>(n - 1)];
        if (!f.has(n) || passthrough_[static_cast<std::size_t>(n - 1)]) {
            s.valid = false;
            continue;
        }
        const double v = f.value(n);
        if (!s.valid) {
            s = {true, v, 0};
            continue;
        }
        const fap::FapInfo& info = fap::fap_info(n);
        const double range = std::max(1, info.max_abs_value());
        const double a_d = one_euro_alpha(opt_.d_cutoff_hz, dt_s);
        s.dx = a_d * (v - s.x) / dt_s + (1 - a_d) * s.dx;
        const double cutoff = opt_.min_cutoff_hz + opt_.beta * std::abs(s.dx) / range;
        const double a = one_euro_alpha(cutoff, dt_s);
        s.x = a * v + (1 - a) * s.x;
        const double out = std::clamp(std::round(s.x), static_cast<double>(info.min_value()),
                                      static_cast<double>(info.max_abs_value()));
        f.set(n, static_cast<std::int32_t>(out));
    }
}

}  // namespace tracker
