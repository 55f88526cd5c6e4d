// SPDX-License-Identifier: MIT
// The per-frame pixel track as CSV: frame,state,confidence then x,y of 19 MPEG-4 points.
#pragma once

#include <array>
#include <filesystem>
#include <string>

#include "fap/atomic_output.hpp"
#include "fap/feature_points.hpp"
#include "tracker/face_tracker.hpp"

namespace tracker::app {

inline constexpr int kNumCsvPoints = 19;
/// The CSV's points, in column order: 3.5 3.6 3.1 3.2 3.3 3.4 4.1 .. 4.6 8.1 .. 8.4 2.2 2.3 9.15.
[[nodiscard]] const std::array<TrackedPoint, kNumCsvPoints>& csv_points();
/// "frame,state,confidence,fp3_5_x,fp3_5_y,...,fp9_15_y" (no newline).
[[nodiscard]] std::string track_csv_header();
/// One row for `r` (no newline): frame number, to_string(state), confidence with 3 decimals,
/// then x,y with 2 decimals per point; empty cells where a point is undefined.
[[nodiscard]] std::string track_csv_row(std::uint32_t frame, const TrackResult& r);

/// Streams rows to `path` (temp name until commit()).
class TrackCsvWriter {
public:
    explicit TrackCsvWriter(const std::filesystem::path& path);
    void write(std::uint32_t frame, const TrackResult& r);
    void finish();  ///< flush and check, no rename (AtomicFile::finish)
    void commit();

private:
    fap::AtomicFile file_;
};

}  // namespace tracker::app
