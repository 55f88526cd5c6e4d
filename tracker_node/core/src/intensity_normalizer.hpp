// SPDX-License-Identifier: MIT
// IntensityNormalizer: maps the face's gray levels onto a canonical face's, so the stages'
// edge and darkness energies see the contrast they were tuned at in a dim room, under a bright
// lamp or behind a webcam's own gamma.
#pragma once

#include <array>
#include <opencv2/core.hpp>

namespace tracker::detail {

/// Quantile mapping of the face region: the gray levels at the face's 2/25/50/75/98 % quantiles go
/// to those of a canonical evenly lit face, piecewise linearly in between (slopes bounded). Any
/// monotonic change of brightness, contrast or gamma is undone (up to 8-bit quantisation). The
/// quantiles are smoothed over frames, so a mouth that opens (more dark pixels) does not flicker
/// the mapping.
class IntensityNormalizer {
public:
    static constexpr int kQuantiles = 5;

    /// Measures the face quantiles of `gray` inside `face` (clipped to the image) and updates the
    /// mapping; `smoothing` is the share of the new measurement (1 = take it as it is).
    void update(const cv::Mat& gray, cv::Rect face, float smoothing);
    /// dst = the mapping applied to src (CV_8UC1; dst may not alias src).
    void apply(const cv::Mat& src, cv::Mat& dst) const;
    [[nodiscard]] bool ready() const { return ready_; }
    /// The face's smoothed quantiles (gray levels), for logs and tests.
    [[nodiscard]] const std::array<float, kQuantiles>& quantiles() const { return q_; }

private:
    std::array<float, kQuantiles> q_{};
    float low_share_ = 0, high_share_ = 0;  // smoothed shares of the darkest / brightest level
    cv::Mat lut_;                           // 1x256 CV_8UC1
    bool ready_ = false;
    bool identity_ = false;  // the face is exposed like the canonical one: copied as it is
};

}  // namespace tracker::detail
