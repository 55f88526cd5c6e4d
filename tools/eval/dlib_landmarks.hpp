// SPDX-License-Identifier: MIT
// dlib's 68 landmarks (iBUG numbering) on a gray image: the one independent measurer the
// comparison harnesses share (eval_likeness, eval_transfer). Built only with dlib.
#pragma once

#include <array>
#include <cstddef>
#include <opencv2/core.hpp>
#include <optional>

namespace fap::eval {

using Landmarks = std::array<cv::Point2d, 68>;

/// The 68 points of the largest face dlib's frontal detector finds in `gray` (8-bit, one
/// channel), in its pixels; nullopt without a face. Frames under 480 px wide are searched at
/// twice their size (the detector finds faces from about 80 px wide).
[[nodiscard]] std::optional<Landmarks> find_landmarks(const cv::Mat& gray);

/// Mean of points from..to (inclusive).
[[nodiscard]] cv::Point2d mean_of(const Landmarks& l, std::size_t from, std::size_t to);

}  // namespace fap::eval
