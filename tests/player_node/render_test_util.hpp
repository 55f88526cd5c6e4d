// SPDX-License-Identifier: MIT
// Image measurements shared by the render tests: skin pixels, eye whites, luma, projections.
#pragma once

#include <algorithm>
#include <opencv2/core.hpp>

#include "player/offscreen_renderer.hpp"

namespace render_test {

/// Skin as the default look renders it: warm, red > green > blue, not too dark or white.
inline bool is_skin(const cv::Vec3b& bgr) {
    const int b = bgr[0], g = bgr[1], r = bgr[2];
    return r > 90 && r > g + 15 && g > b && r - b > 40 && r < 255 - 2;
}

/// Sclera: bright and nearly grey.
inline bool is_eye_white(const cv::Vec3b& bgr) {
    const int lo = std::min({bgr[0], bgr[1], bgr[2]});
    const int hi = std::max({bgr[0], bgr[1], bgr[2]});
    return lo > 170 && hi - lo < 30;
}

struct SkinStats {
    int count = 0;
    cv::Point2d centroid;
    cv::Rect bbox;
};

inline SkinStats skin_stats(const cv::Mat& bgr) {
    SkinStats s;
    double sx = 0, sy = 0;
    int x0 = bgr.cols, y0 = bgr.rows, x1 = -1, y1 = -1;
    for (int y = 0; y < bgr.rows; ++y) {
        for (int x = 0; x < bgr.cols; ++x) {
            if (is_skin(bgr.at<cv::Vec3b>(y, x))) {
                ++s.count;
                sx += x;
                sy += y;
                x0 = std::min(x0, x);
                y0 = std::min(y0, y);
                x1 = std::max(x1, x);
                y1 = std::max(y1, y);
            }
        }
    }
    if (s.count > 0) {
        s.centroid = {sx / s.count, sy / s.count};
        s.bbox = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
    }
    return s;
}

inline int count_eye_white(const cv::Mat& bgr) {
    int n = 0;
    for (int y = 0; y < bgr.rows; ++y) {
        for (int x = 0; x < bgr.cols; ++x) {
            n += is_eye_white(bgr.at<cv::Vec3b>(y, x)) ? 1 : 0;
        }
    }
    return n;
}

inline double mean_luma(const cv::Mat& bgr) {
    const cv::Scalar m = cv::mean(bgr);
    return 0.114 * m[0] + 0.587 * m[1] + 0.299 * m[2];
}

/// Pixel rectangle covering a face-plane box [x0,x1]x[y0,y1] at depth z under r's camera.
inline cv::Rect project_box(const player::OffscreenRenderer& r, float x0, float y0, float x1,
                            float y1, float z) {
    const auto a = r.project({x0, y1, z});
    const auto b = r.project({x1, y0, z});
    const cv::Rect box(cv::Point(static_cast<int>(a[0]), static_cast<int>(a[1])),
                       cv::Point(static_cast<int>(b[0]), static_cast<int>(b[1])));
    return box & cv::Rect(0, 0, r.width(), r.height());
}

}  // namespace render_test
