// SPDX-License-Identifier: MIT
// The overlay video: input frames with the tracked features drawn (the paper's figure 2).
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "fap/atomic_output.hpp"
#include "tracker/face_tracker.hpp"
#include "tracker/init_boxes.hpp"

namespace tracker::node {

/// Draws on `bgr` (CV_8UC3, the frame `r` was tracked on): the init boxes moved with the head,
/// pupils (circles; a bar when the eye is closed), brows (inner-middle-outer polyline), lid lines,
/// lip points and outer lip outline, nose base, and a status line (frame, state, confidence,
/// mouth shape, held groups). Features the data check held are drawn in orange.
void draw_overlay(cv::Mat& bgr, const TrackResult& r, const InitBoxes& boxes, std::uint32_t frame);

/// Empty when `path` has a video extension the overlay writer knows (.mp4 .mkv .mov .webm .avi,
/// any case); otherwise what is wrong ("unknown video extension '.xyz', expected ..."), for a
/// usage error before the run.
[[nodiscard]] std::string overlay_extension_error(const std::filesystem::path& path);

/// Writes the overlay video to a temporary name, renamed by commit(). The codec follows the
/// extension: .mp4/.mkv H.264 (mp4v if H.264 is unavailable), .webm VP8, .avi MJPG.
/// Throws fap::InputError naming the file for another extension or when no encoder opens.
class OverlayWriter {
public:
    OverlayWriter(const std::filesystem::path& path, cv::Size size, double fps);
    void write(const cv::Mat& bgr);
    void finish();  ///< close the encoder and check the file reads back whole, no rename
    void commit();

private:
    fap::AtomicOutput file_;  // declared first: the writer is closed before it is removed
    cv::VideoWriter writer_;
    long long written_ = 0;
    cv::Size pad_;  ///< columns, rows added to make an odd frame even
    cv::Mat padded_;
    bool finished_ = false;
};

}  // namespace tracker::node
