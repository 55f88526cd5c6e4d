// SPDX-License-Identifier: MIT
// Source time (the clock every frame is stamped with) and the latency figures the nodes report.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace fap {

/// The clock of FapFrame::timestamp_ns on the wire: CLOCK_REALTIME (std::chrono::system_clock)
/// in ns since the Unix epoch. Every process on one host reads the same clock, and two hosts whose
/// clocks are synchronised (NTP, PTP) share it to within their synchronisation error, so a
/// receiver's latency is simply its now minus the frame's source time.
[[nodiscard]] std::int64_t source_time_now_ns();

/// Milliseconds from `source_ns` (a source time) to now, or nullopt when `source_ns` is more than
/// kMaxSourceSkewMs away from now in either direction: the stream then carries a media time (a
/// .fap file's frame / fps, a test's 0), not a source time, and there is no latency to measure.
[[nodiscard]] std::optional<double> ms_since_source(std::int64_t source_ns);
inline constexpr double kMaxSourceSkewMs = 10'000;

/// The median, 99th percentile and maximum of some measurements (milliseconds), and how many there
/// were; all 0 when there were none.
struct Percentiles {
    double median = 0;
    double p99 = 0;
    double max = 0;
    std::size_t count = 0;
};
/// Nearest-rank percentiles of `values` (any order).
[[nodiscard]] Percentiles percentiles_of(std::vector<double> values);

}  // namespace fap
