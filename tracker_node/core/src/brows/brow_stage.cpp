// SPDX-License-Identifier: MIT
// Eyebrow stage (4.3.2): the brow's dark ridge found above the eye and traced to its ends.
#include <algorithm>
#include <cmath>

#include "pixel_probes.hpp"
#include "tracker/stages.hpp"

namespace tracker {

BrowFit find_brow(const cv::Mat& gray, float x, float y_top, float y_bottom, int inner_dir,
                  float max_inner, float max_outer, float end_fraction, const BrowPrior* prior) {
    BrowFit fit;
    const int y0 = std::max(3, static_cast<int>(std::floor(y_top)));
    const int y1 = std::min(gray.rows - 4, static_cast<int>(std::ceil(y_bottom)));
    if (y1 - y0 < 3 || x < 6 || x > static_cast<float>(gray.cols - 7)) {
        return fit;
    }
    // Energy per row: darkness against the skin 3 rows above and below (pixel value and edges).
    constexpr int kD = 3;
    float best = 0;
    int best_y = -1;
    std::array<float, 256> depth{};
    const int n = std::min(y1 - y0 + 1, 256);
    for (int i = 0; i < n; ++i) {
        const float yy = static_cast<float>(y0 + i);
        const float c = detail::column_mean(gray, x, yy, 3);
        const float up = detail::column_mean(gray, x, yy - kD, 3);
        const float down = detail::column_mean(gray, x, yy + kD, 3);
        depth[static_cast<std::size_t>(i)] = 0.6f * (up - c) + 0.4f * (down - c);
        best = std::max(best, depth[static_cast<std::size_t>(i)]);
    }
    if (best <= 2.0f) {
        return fit;
    }
    // Coming down from the forehead, the first local maximum that is strong enough is the brow
    // (lower, darker bands belong to the eye).
    for (int i = 1; i + 1 < n; ++i) {
        const float d = depth[static_cast<std::size_t>(i)];
        if (d >= 0.7f * best && d >= depth[static_cast<std::size_t>(i - 1)] &&
            d >= depth[static_cast<std::size_t>(i + 1)]) {
            best_y = i;
            break;
        }
    }
    if (best_y < 0) {
        return fit;
    }
    const float sub = detail::parabola_peak(depth[static_cast<std::size_t>(best_y - 1)],
                                            depth[static_cast<std::size_t>(best_y)],
                                            depth[static_cast<std::size_t>(best_y + 1)]);
    // The energy peaks near the band's upper edge when the brow is thicker than 2 kD; the brow
    // line (4.3/4.4) is the middle of the band: the midpoint of its upper and lower edges.
    float cy = static_cast<float>(y0 + best_y) + sub;
    {
        float up_best = 0;
        float lo_best = 0;
        float up_y = cy;
        float lo_y = cy;
        for (int dy = -kD - 1; dy <= kD + 3; ++dy) {
            const float yy = std::round(cy) + static_cast<float>(dy);
            const float gdown = detail::column_mean(gray, x, yy + 0.5f, 3) -
                                detail::column_mean(gray, x, yy - 0.5f, 3);
            if (dy <= 1 && -gdown > up_best) {
                up_best = -gdown;
                up_y = yy;
            }
            if (dy >= 0 && gdown > lo_best) {
                lo_best = gdown;
                lo_y = yy;
            }
        }
        if (up_best > 0 && lo_best > 0 && lo_y > up_y) {
            cy = 0.5f * (up_y + lo_y) + 0.5f;  // each edge lies between rows yy and yy + 1
        }
    }
    const float centre_depth = depth[static_cast<std::size_t>(best_y)];
    fit.middle = {x, cy};
    fit.depth = centre_depth;
    // Trace the ridge both ways (Fig. 9) as the darkest smooth path, and end it where its depth
    // drops (the brow ends fade, so a fixed threshold ends too early or runs into the temple).
    const auto trace = [&](int dir, float max_len, float predicted_dx, bool towards_nose) {
        detail::DarkPath path;
        detail::trace_dark_path(gray, {x, cy}, dir, static_cast<int>(std::lround(max_len)) + 6,
                                0.0f, 12, 1, 0.1f * centre_depth, {kD, false}, path);
        constexpr int kWindow = 4;
        if (path.cols < 2 * kWindow + 2) {
            return cv::Point2f(x + static_cast<float>(dir) * 0.5f * max_len, cy);
        }
        const float pk = prior != nullptr ? predicted_dx : 0.7f * max_len;
        const float pw = prior != nullptr ? prior->prior_px : 0.35f * max_len;
        const detail::LineEnd e =
                detail::find_line_end(path, kWindow, centre_depth,
                                      centre_depth / std::max(1.0f, pw * pw), pk, end_fraction);
        // An inner end past the reach means the ridge ran on into the shading of the nose
        // bridge: keep the expected end, on the traced ridge. (Outer ends may run far when the
        // head turns.)
        if (towards_nose && prior != nullptr && static_cast<float>(e.last) >= max_len - 2) {
            const float k = std::clamp(pk, 0.0f, max_len);
            const auto ki = static_cast<std::size_t>(std::lround(k));
            return cv::Point2f(x + static_cast<float>(dir) * k, path.y[ki]);
        }
        return cv::Point2f(x + static_cast<float>(dir) * e.k,
                           path.y[static_cast<std::size_t>(e.last)]);
    };
    fit.inner = trace(inner_dir, max_inner, prior ? std::abs(prior->inner_x - x) : 0.0f, true);
    fit.outer = trace(-inner_dir, max_outer, prior ? std::abs(prior->outer_x - x) : 0.0f, false);
    fit.valid = true;
    return fit;
}

}  // namespace tracker
