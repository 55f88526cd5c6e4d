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
// The canonical face's finer quantile function (share -> gray level, franck frame 0's face region
// as above), for the share of pixels a clipped exposure merged into its darkest or brightest
// level.
constexpr std::array<float, 27> kFineShares = {0.0f,  0.005f, 0.01f, 0.02f, 0.04f,  0.06f, 0.08f,
                                               0.1f,  0.125f, 0.15f, 0.2f,  0.25f,  0.3f,  0.4f,
                                               0.5f,  0.6f,   0.7f,  0.75f, 0.8f,   0.85f, 0.9f,
                                               0.94f, 0.96f,  0.98f, 0.99f, 0.995f, 1.0f};
constexpr std::array<float, 27> kFineCanonical = {23,  42,  45,  53,  62,  74,  79,  86,  92,
                                                  95,  103, 111, 117, 129, 138, 146, 158, 164,
                                                  170, 175, 184, 189, 194, 199, 206, 209, 216};
// A face whose darkest (brightest) gray level holds more than this share of its pixels had its
// shadows crushed (highlights blown) by the exposure: that level stands for every gray level the
// canonical face has over that share, and maps to the canonical level at the middle of it.
constexpr float kClippedShare = 0.03f;

float canonical_at(float share) {
    share = std::clamp(share, 0.0f, 1.0f);
    std::size_t i = 1;
    while (i + 1 < kFineShares.size() && kFineShares[i] < share) {
        ++i;
    }
    const float t = (share - kFineShares[i - 1]) / (kFineShares[i] - kFineShares[i - 1]);
    return kFineCanonical[i - 1] + t * (kFineCanonical[i] - kFineCanonical[i - 1]);
}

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
    // The darkest and brightest levels present, and the shares of pixels on them.
    int lo = 0;
    while (lo < 255 && hist[static_cast<std::size_t>(lo)] == 0) {
        ++lo;
    }
    int hi = 255;
    while (hi > 0 && hist[static_cast<std::size_t>(hi)] == 0) {
        --hi;
    }
    const float nf = static_cast<float>(n);
    const float low_share = static_cast<float>(hist[static_cast<std::size_t>(lo)]) / nf;
    const float high_share = static_cast<float>(hist[static_cast<std::size_t>(hi)]) / nf;
    const float a = ready_ ? std::clamp(smoothing, 0.0f, 1.0f) : 1.0f;
    for (std::size_t i = 0; i < kQuantiles; ++i) {
        q_[i] = ready_ ? (1 - a) * q_[i] + a * q[i] : q[i];
    }
    low_share_ = ready_ ? (1 - a) * low_share_ + a * low_share : low_share;
    high_share_ = ready_ ? (1 - a) * high_share_ + a * high_share : high_share;
    // Piecewise linear through (0, 0), the quantile pairs and (255, 255); knots kept increasing.
    // A clipped end replaces the quantiles inside its level by that level's own knot (the
    // canonical level at the middle of its share) and a knot half a level further in at the
    // canonical level of its whole share: a crushed shadow is undone as far as it can be, rather
    // than the slope bound dragging every quantile above it down.
    const bool low_clipped = low_share_ > kClippedShare;
    const bool high_clipped = high_share_ > kClippedShare;
    std::array<float, kQuantiles + 4> from{};
    std::array<float, kQuantiles + 4> to{};
    std::size_t m = 0;
    const auto add = [&](float f, float t, bool free_slope) {
        if (m == 0) {
            from[0] = f;
            to[0] = t;
            m = 1;
            return;
        }
        f = std::max(from[m - 1] + 0.5f, f);
        const float span = f - from[m - 1];
        from[m] = f;
        to[m] = free_slope
                        ? std::max(to[m - 1], t)
                        : std::clamp(t, to[m - 1] + kMinSlope * span, to[m - 1] + kMaxSlope * span);
        ++m;
    };
    const auto lo_f = static_cast<float>(lo);
    const auto hi_f = static_cast<float>(hi);
    if (low_clipped) {
        if (lo > 0) {
            add(0, 0, false);
        }
        add(lo_f, canonical_at(0.5f * low_share_), lo > 0);
        add(lo_f + 0.5f, canonical_at(low_share_), true);
    } else {
        add(0, 0, false);
    }
    for (std::size_t i = 0; i < kQuantiles; ++i) {
        if ((low_clipped && (kShares[i] <= low_share_ || q_[i] <= lo_f + 0.5f)) ||
            (high_clipped && (kShares[i] >= 1 - high_share_ || q_[i] >= hi_f - 0.5f))) {
            continue;
        }
        add(q_[i], kCanonical[i], false);
    }
    if (high_clipped) {
        add(hi_f - 0.5f, canonical_at(1 - high_share_), false);
        add(hi_f, canonical_at(1 - 0.5f * high_share_), true);
        if (hi < 255) {
            add(255, 255, true);
        }
    } else {
        add(255, 255, true);
    }
    to[m - 1] = std::max(to[m - 1], to[m - 2]);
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
        while (seg + 2 < m && x > from[seg + 1]) {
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
