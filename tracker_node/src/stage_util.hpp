// SPDX-License-Identifier: MIT
// Small pixel helpers shared by the tracking stages (bounds-clamped reads, box means, peaks).
#pragma once

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

namespace tracker::detail {

/// Bilinear gray value at (x, y), clamped to the image.
inline float pixel(const cv::Mat& g, float x, float y) {
    x = std::clamp(x, 0.0f, static_cast<float>(g.cols - 1));
    y = std::clamp(y, 0.0f, static_cast<float>(g.rows - 1));
    const int x0 = std::min(static_cast<int>(x), g.cols - 2 < 0 ? 0 : g.cols - 2);
    const int y0 = std::min(static_cast<int>(y), g.rows - 2 < 0 ? 0 : g.rows - 2);
    const float fx = x - static_cast<float>(x0);
    const float fy = y - static_cast<float>(y0);
    const std::uint8_t* r0 = g.ptr<std::uint8_t>(y0);
    const std::uint8_t* r1 = g.ptr<std::uint8_t>(std::min(y0 + 1, g.rows - 1));
    const int x1 = std::min(x0 + 1, g.cols - 1);
    const float top = static_cast<float>(r0[x0]) * (1 - fx) + static_cast<float>(r0[x1]) * fx;
    const float bot = static_cast<float>(r1[x0]) * (1 - fx) + static_cast<float>(r1[x1]) * fx;
    return top * (1 - fy) + bot * fy;
}

/// Mean of the pixels of `r` clipped to the image (0 if nothing is left).
inline float box_mean(const cv::Mat& g, cv::Rect r) {
    r &= cv::Rect(0, 0, g.cols, g.rows);
    if (r.empty()) {
        return 0;
    }
    int sum = 0;
    for (int y = r.y; y < r.y + r.height; ++y) {
        const std::uint8_t* p = g.ptr<std::uint8_t>(y);
        for (int x = r.x; x < r.x + r.width; ++x) {
            sum += p[x];
        }
    }
    return static_cast<float>(sum) / static_cast<float>(r.area());
}

/// Mean gray level of row y (rounded) over columns x-hw .. x+hw (x rounded), clamped.
inline float column_mean(const cv::Mat& g, float x, float y, int hw) {
    const int yi = std::clamp(static_cast<int>(std::lround(y)), 0, g.rows - 1);
    const int xi = static_cast<int>(std::lround(x));
    const std::uint8_t* p = g.ptr<std::uint8_t>(yi);
    int sum = 0;
    for (int dx = -hw; dx <= hw; ++dx) {
        sum += p[std::clamp(xi + dx, 0, g.cols - 1)];
    }
    return static_cast<float>(sum) / static_cast<float>(2 * hw + 1);
}

/// Offset (-0.5..0.5) of the vertex of the parabola through (-1,a), (0,b), (1,c).
inline float parabola_peak(float a, float b, float c) {
    const float den = a - 2 * b + c;
    if (std::abs(den) < 1e-6f) {
        return 0;
    }
    return std::clamp(0.5f * (a - c) / den, -0.5f, 0.5f);
}

}  // namespace tracker::detail
