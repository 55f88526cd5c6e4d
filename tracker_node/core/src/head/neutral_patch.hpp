// SPDX-License-Identifier: MIT
// A texture patch of the neutral frame matched on later frames at the face's current size and
// roll: a template match is neither scale- nor rotation-invariant (an upright patch matched on a
// rolled face slides: the nose tip's up the nose, reading a nod; 20 % smaller and the eye
// corners slid onto the lids).
#pragma once

#include <opencv2/core.hpp>

namespace tracker::detail {

class NeutralPatch {
public:
    NeutralPatch() = default;
    /// The patch `rect` of the neutral work image, about its `point` (work pixels). The image
    /// is shared, not copied: it must not be written afterwards.
    NeutralPatch(const cv::Mat& neutral_work, const cv::Rect& rect, cv::Point2f point);

    [[nodiscard]] bool empty() const { return neutral_.empty(); }
    /// The patch as a face at `scale` (against the neutral) and `roll` (radians, clockwise on
    /// screen positive, as the head frame's) shows it. Resampled from the neutral image only when
    /// the scale moved by over 3 % or the roll by over a degree since the last resampling;
    /// within those of the neutral, the neutral patch itself.
    const cv::Mat& at(float scale, float roll);
    /// Where the point lies in the patch `at` gave last (from its top-left).
    [[nodiscard]] cv::Point2f offset() const { return offset_; }
    /// The neutral patch and its point's offset in it.
    [[nodiscard]] const cv::Mat& neutral() const { return neutral_; }
    [[nodiscard]] cv::Point2f neutral_offset() const { return neutral_offset_; }

private:
    cv::Mat image_;    // the neutral work image (shared)
    cv::Mat neutral_;  // the patch as learned
    cv::Point2f point_{};
    cv::Point2f neutral_offset_{};
    cv::Mat current_;
    cv::Point2f offset_{};
    float scale_ = 1.0f;
    float roll_ = 0.0f;
};

}  // namespace tracker::detail
