// SPDX-License-Identifier: MIT
// source_time_now_ns, ms_since_source and percentiles_of.
#include "fap/latency.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace fap {

std::int64_t source_time_now_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
                   std::chrono::system_clock::now().time_since_epoch())
            .count();
}

std::optional<double> ms_since_source(std::int64_t source_ns) {
    // Modulo 2^64, so any int64 a sender put on the wire is safe to subtract.
    const auto ns = static_cast<std::int64_t>(static_cast<std::uint64_t>(source_time_now_ns()) -
                                              static_cast<std::uint64_t>(source_ns));
    const double ms = static_cast<double>(ns) / 1e6;
    if (!(std::abs(ms) <= kMaxSourceSkewMs)) {
        return std::nullopt;
    }
    return ms;
}

Percentiles percentiles_of(std::vector<double> values) {
    Percentiles p;
    p.count = values.size();
    if (values.empty()) {
        return p;
    }
    std::sort(values.begin(), values.end());
    const auto at = [&values](double q) {
        const auto i = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1) + 0.5);
        return values[std::min(i, values.size() - 1)];
    };
    p.median = at(0.5);
    p.p99 = at(0.99);
    p.max = values.back();
    return p;
}

}  // namespace fap
