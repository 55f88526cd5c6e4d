// SPDX-License-Identifier: MIT
#include "intensity_normalizer.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

namespace tracker::detail {

namespace {

constexpr std::array<float, IntensityNormalizer::kQuantiles> kShares = {0.02f, 0.25f, 0.5f, 0.75f,
                                                                        0.98f};
// The canonical face: franck.webm frame 0's face region (brows to below the mouth, GT boxes), the
// clip the stages were tuned on, so that on well-lit video the mapping is close to the identity.
constexpr std::array<float, IntensityNormalizer::kQuantiles> kCanonical = {53.0f, 111.0f, 138.0f,
                                                                           164.0f, 199.0f};
// The mapping's slope is kept within these bounds, so that a face with flat skin (most pixels
// within a few gray levels) does not get its noise stretched.
constexpr float kMinSlope = 0.25f;
constexpr float kMaxSlope = 6.0f;
// A face already exposed like the canonical one (every quantile within kKeepBelow gray levels)
// is left as it is; from there the mapping fades in, fully applied from kMapAbove. Well-lit
// video is then tracked exactly as without the normalisation.
constexpr float kKeepBelow = 20.0f;
constexpr float kMapAbove = 40.0f;
// Below this spread (gray levels between the 2 % and 98 % quantiles) the region holds no face
// (a black or flat frame); the mapping is left as it was rather than stretching noise.
constexpr float kMinSpread = 6.0f;

}  // namespace

void IntensityNormalizer::update(const cv::Mat& gray, cv::Rect face, float smoothing) {
    face &= cv::Rect(0, 0, gray.cols, gray.rows);
    if (face.area() < 16) {
        return;
    }
    std::array<int, 256> hist{};
    // Every second row and column: the quantiles of a face region need no more.
    int n = 0;
    for (int y = face.y; y < face.y + face.height; y += 2) {
        const std::uint8_t* p = gray.ptr<std::uint8_t>(y);
        for (int x = face.x; x < face.x + face.width; x += 2) {
            ++hist[p[x]];
            ++n;
        }
    }
    std::array<float, kQuantiles> q{};
    int cum = 0;
    std::size_t qi = 0;
    for (int v = 0; v < 256 && qi < kQuantiles; ++v) {
        const int before = cum;
        cum += hist[static_cast<std::size_t>(v)];
        while (qi < kQuantiles && static_cast<float>(cum) >= kShares[qi] * static_cast<float>(n)) {
            // Interpolate within the bin so the quantile moves smoothly with the light.
            const float want = kShares[qi] * static_cast<float>(n);
            const float in_bin =
                    hist[static_cast<std::size_t>(v)] > 0
                            ? (want - static_cast<float>(before)) /
                                      static_cast<float>(hist[static_cast<std::size_t>(v)])
                            : 0.5f;
            q[qi++] = static_cast<float>(v) - 0.5f + in_bin;
        }
    }
    if (q[kQuantiles - 1] - q[0] < kMinSpread) {
        return;
    }
    const float a = ready_ ? std::clamp(smoothing, 0.0f, 1.0f) : 1.0f;
    for (std::size_t i = 0; i < kQuantiles; ++i) {
        q_[i] = ready_ ? (1 - a) * q_[i] + a * q[i] : q[i];
    }
    // Piecewise linear through (0, 0), the quantile pairs and (255, 255); knots kept increasing.
    std::array<float, kQuantiles + 2> from{};
    std::array<float, kQuantiles + 2> to{};
    from[0] = 0;
    to[0] = 0;
    for (std::size_t i = 0; i < kQuantiles; ++i) {
        from[i + 1] = std::max(from[i] + 0.5f, q_[i]);
        const float span = from[i + 1] - from[i];
        to[i + 1] = std::clamp(kCanonical[i], to[i] + kMinSlope * span, to[i] + kMaxSlope * span);
    }
    from[kQuantiles + 1] = std::max(from[kQuantiles] + 0.5f, 255.0f);
    to[kQuantiles + 1] = 255;
    float deviation = 0;
    for (std::size_t i = 0; i < kQuantiles; ++i) {
        deviation = std::max(deviation, std::abs(q_[i] - kCanonical[i]));
    }
    const float weight =
            std::clamp((deviation - kKeepBelow) / (kMapAbove - kKeepBelow), 0.0f, 1.0f);
    lut_.create(1, 256, CV_8UC1);
    std::size_t seg = 0;
    for (int v = 0; v < 256; ++v) {
        const float x = static_cast<float>(v);
        while (seg + 2 < from.size() && x > from[seg + 1]) {
            ++seg;
        }
        const float t = std::clamp((x - from[seg]) / (from[seg + 1] - from[seg]), 0.0f, 1.0f);
        const float mapped = to[seg] + t * (to[seg + 1] - to[seg]);
        lut_.at<std::uint8_t>(0, v) = cv::saturate_cast<std::uint8_t>(x + weight * (mapped - x));
    }
    identity_ = weight == 0.0f;
    ready_ = true;
}

void IntensityNormalizer::apply(const cv::Mat& src, cv::Mat& dst) const {
    if (!ready_ || identity_) {
        src.copyTo(dst);
        return;
    }
    cv::LUT(src, lut_, dst);
}

}  // namespace tracker::detail
