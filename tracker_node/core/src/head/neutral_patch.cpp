// SPDX-License-Identifier: MIT
#include "head/neutral_patch.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace tracker::detail {
namespace {

// Resampled once the scale moved by over this share, or the roll by over this (1 degree).
constexpr float kRescale = 0.03f;
constexpr float kReroll = 0.0175f;

}  // namespace

NeutralPatch::NeutralPatch(const cv::Mat& neutral_work, const cv::Rect& rect, cv::Point2f point)
    : image_(neutral_work),
      neutral_(neutral_work(rect).clone()),
      point_(point),
      neutral_offset_(point - cv::Point2f(static_cast<float>(rect.x), static_cast<float>(rect.y))),
      current_(neutral_),
      offset_(neutral_offset_) {}

const cv::Mat& NeutralPatch::at(float scale, float roll) {
    const bool rescale =
            std::abs(scale - scale_) > kRescale * scale_ && scale > 0.3f && scale < 3.0f;
    if (empty() || (!rescale && std::abs(roll - roll_) <= kReroll)) {
        return current_;
    }
    const float s = rescale ? scale : scale_;
    const bool neutral_size = std::abs(s - 1.0f) <= kRescale;
    const bool level = std::abs(roll) <= kReroll;
    scale_ = neutral_size ? 1.0f : s;
    roll_ = level ? 0.0f : roll;
    if (neutral_size && level) {
        current_ = neutral_;
        offset_ = neutral_offset_;
        return current_;
    }
    current_ = cv::Mat();  // its own pixels: it may share the neutral patch's
    const cv::Size size(
            std::max(3, static_cast<int>(std::lround(static_cast<float>(neutral_.cols) * scale_))),
            std::max(3, static_cast<int>(std::lround(static_cast<float>(neutral_.rows) * scale_))));
    offset_ = cv::Point2f(
            neutral_offset_.x * static_cast<float>(size.width) / static_cast<float>(neutral_.cols),
            neutral_offset_.y * static_cast<float>(size.height) /
                    static_cast<float>(neutral_.rows));
    if (level) {
        cv::resize(neutral_, current_, size, 0, 0,
                   scale_ < 1.0f ? cv::INTER_AREA : cv::INTER_LINEAR);
        return current_;
    }
    // A patch pixel p shows the neutral image at the point plus (p - offset) turned back by the
    // roll and shrunk back to the neutral size.
    const float c = std::cos(roll_) / scale_;
    const float sn = std::sin(roll_) / scale_;
    const cv::Matx23f to_neutral(c, sn, point_.x - (c * offset_.x + sn * offset_.y), -sn, c,
                                 point_.y - (-sn * offset_.x + c * offset_.y));
    cv::warpAffine(image_, current_, to_neutral, size, cv::INTER_CUBIC | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REPLICATE);
    return current_;
}

}  // namespace tracker::detail
