// SPDX-License-Identifier: MIT
// The overlay: input frames with the tracked features drawn (the paper's figure 2).
#pragma once

#include <opencv2/core.hpp>

#include "tracker/face_tracker.hpp"
#include "tracker/init_boxes.hpp"

namespace tracker::app {

/// Draws on `bgr` (CV_8UC3, the frame `r` was tracked on): the init boxes moved with the head,
/// pupils (circles; a bar when the eye is closed), brows (inner-middle-outer polyline), lid lines,
/// lip points and outer lip outline, nose base, and a status line (frame, state, confidence,
/// mouth shape, held groups). Features the data check held are drawn in orange.
void draw_overlay(cv::Mat& bgr, const TrackResult& r, const InitBoxes& boxes, std::uint32_t frame);

}  // namespace tracker::app
