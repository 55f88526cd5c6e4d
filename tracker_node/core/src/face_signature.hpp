// SPDX-License-Identifier: MIT
// FaceSignature: a small zero-mean thumbnail of the person's neutral face region, to tell whether
// a region of a frame still shows that face (presence, occlusion, a cut) and to verify a
// re-acquired face before the tracker trusts it.
#pragma once

#include <opencv2/core.hpp>

namespace tracker::detail {

class FaceSignature {
public:
    /// Thumbnail size: enough for the layout of eyes, brows, nose and mouth, not their detail
    /// (which moves with expression).
    static constexpr int kWidth = 24;
    static constexpr int kHeight = 28;

    /// Where the face region lies in a frame: `to_image` maps thumbnail pixel coordinates to
    /// image ones (the head frame's position, rotation and scale), `bounds` is the region's
    /// bounding box in the image.
    struct Placement {
        cv::Matx23f to_image;
        cv::Rect bounds;
    };

    FaceSignature() = default;
    /// Learns the face where `at` places it in `gray`.
    FaceSignature(const cv::Mat& gray, const Placement& at);
    /// Normalised correlation (-1..1) of the region `at` places in `gray` with the learned face;
    /// -1 when the region is mostly outside the image or flat (a black frame).
    [[nodiscard]] float similarity(const cv::Mat& gray, const Placement& at) const;
    [[nodiscard]] bool empty() const { return thumb_.empty(); }

private:
    [[nodiscard]] bool thumbnail(const cv::Mat& gray, const Placement& at, cv::Mat& out) const;
    cv::Mat thumb_;  // CV_32F, zero mean, unit norm
    mutable cv::Mat sampled_;
    mutable cv::Mat small_;
    mutable cv::Mat scratch_;
};

}  // namespace tracker::detail
