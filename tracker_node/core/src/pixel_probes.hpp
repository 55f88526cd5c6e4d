// SPDX-License-Identifier: MIT
// Small pixel helpers shared by the tracking stages (bounds-clamped reads, valleys, peaks).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>

namespace tracker::detail {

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

/// A dark line traced column by column: the row (sub-pixel, image y) and valley depth per column.
constexpr int kMaxPathCols = 160;
struct DarkPath {
    int cols = 0;
    std::array<float, kMaxPathCols> y{};
    std::array<float, kMaxPathCols> depth{};
};

/// How a dark line's valley depth is measured at a pixel: darker than the rows `half_gap` above
/// and below; `use_min` takes the lighter-side minimum (a line between two bright bands, the
/// lips), otherwise the mean (a band with a darker fold on one side, the brows).
struct ValleySpec {
    int half_gap = 3;
    bool use_min = true;
};

/// Valley depth at whole-pixel row y of column xi (inside the image); rows clamped.
inline float column_valley(const cv::Mat& g, int xi, int y, const ValleySpec& v) {
    const auto at = [&](int row) {
        return static_cast<float>(g.ptr<std::uint8_t>(std::clamp(row, 0, g.rows - 1))[xi]);
    };
    const float above = at(y - v.half_gap);
    const float below = at(y + v.half_gap);
    return (v.use_min ? std::min(above, below) : 0.5f * (above + below)) - at(y);
}

/// Valley depth at (x, y), both rounded to the pixel, clamped to the image.
inline float valley_depth(const cv::Mat& g, float x, float y, const ValleySpec& v) {
    return column_valley(g, std::clamp(static_cast<int>(std::lround(x)), 0, g.cols - 1),
                         static_cast<int>(std::lround(y)), v);
}

/// Traces the darkest path from `start` in x direction `dir` for up to `max_len` columns by
/// dynamic programming: rows within `band` of the straight line of `slope` (dy/dx), at most 1 row
/// change per column, each change costing `turn_cost`; the path starts within `start_band` rows
/// of start.y. The best end state is backtracked into one path.
inline void trace_dark_path(const cv::Mat& g, cv::Point2f start, int dir, int max_len, float slope,
                            int band, int start_band, float turn_cost, const ValleySpec& v,
                            DarkPath& out) {
    constexpr int kMaxBand = 14;
    constexpr int kMaxRows = 2 * kMaxBand + 1;
    band = std::clamp(band, 1, kMaxBand);
    const int rows = 2 * band + 1;
    out.cols = 0;
    const int n = std::clamp(max_len, 0, kMaxPathCols);
    // Not zeroed (40 KB a call): every cell read below is written first.
    std::array<float, kMaxPathCols * kMaxRows> score;
    std::array<float, kMaxPathCols * kMaxRows> depth;
    std::array<std::int8_t, kMaxPathCols * kMaxRows> from;
    const auto cell = [](int k, int r) { return static_cast<std::size_t>(k * kMaxRows + r); };
    const float max_x = static_cast<float>(g.cols - 2);
    const auto row_y = [&](int k, int r) {
        return std::round(start.y + slope * static_cast<float>(dir * k)) +
               static_cast<float>(r - band);
    };
    int cols = 0;
    for (int k = 0; k < n; ++k) {
        const float x = start.x + static_cast<float>(dir * k);
        if (x < 1 || x > max_x) {
            break;
        }
        // The column is rounded once, and the rows are whole numbers already.
        const auto xi = static_cast<int>(std::lround(x));
        const int top = static_cast<int>(row_y(k, 0));
        for (int r = 0; r < rows; ++r) {
            depth[cell(k, r)] = column_valley(g, xi, top + r, v);
        }
        ++cols;
    }
    if (cols == 0) {
        return;
    }
    constexpr float kNeg = -1e9f;
    for (int r = 0; r < rows; ++r) {
        score[cell(0, r)] = std::abs(r - band) <= start_band ? depth[cell(0, r)] : kNeg;
    }
    for (int k = 1; k < cols; ++k) {
        for (int r = 0; r < rows; ++r) {
            float best = kNeg;
            std::int8_t bd = 0;
            for (int dr = -1; dr <= 1; ++dr) {
                const int q = r + dr;
                if (q < 0 || q >= rows) {
                    continue;
                }
                const float s = score[cell(k - 1, q)] - (dr != 0 ? turn_cost : 0.0f);
                if (s > best) {
                    best = s;
                    bd = static_cast<std::int8_t>(dr);
                }
            }
            score[cell(k, r)] = best + std::max(0.0f, depth[cell(k, r)]);
            from[cell(k, r)] = bd;
        }
    }
    int r = 0;
    for (int q = 1; q < rows; ++q) {
        if (score[cell(cols - 1, q)] > score[cell(cols - 1, r)]) {
            r = q;
        }
    }
    for (int k = cols - 1; k >= 0; --k) {
        const float sub = r > 0 && r + 1 < rows
                                  ? parabola_peak(depth[cell(k, r - 1)], depth[cell(k, r)],
                                                  depth[cell(k, r + 1)])
                                  : 0.0f;
        out.y[static_cast<std::size_t>(k)] = row_y(k, r) + sub;
        out.depth[static_cast<std::size_t>(k)] = depth[cell(k, r)];
        if (k > 0) {
            r += from[cell(k, r)];
        }
    }
    out.cols = cols;
}

/// End of a dark line along a traced path: the column with the sharpest drop of the mean depth
/// over `window` columns inside against `window` outside (the inside capped at `ref_depth`),
/// minus a quadratic prior `prior` * (k - predicted_k)^2, then extended outwards while the depth
/// stays above `end_fraction` of the inside depth (a line that thins out still counts).
/// `squared_drop` measures the drop in squared depth (over ref_depth): the end of a deep line
/// then beats the fading of a shallow one beyond it (a blurred lip line running into a crease).
struct LineEnd {
    float k =
            0;  ///< column index along the path, sub-pixel, at the boundary of the last dark column
    int last = 0;        ///< last dark column
    float in_depth = 0;  ///< mean depth just inside
    float step = 0;      ///< inside minus outside depth
    bool valid = false;
};
inline LineEnd find_line_end(const DarkPath& p, int window, float ref_depth, float prior,
                             float predicted_k, float end_fraction, bool squared_drop = false) {
    LineEnd e;
    const int cols = p.cols;
    std::array<float, kMaxPathCols> st{};
    std::array<float, kMaxPathCols> in_d{};
    std::array<float, kMaxPathCols> out_d{};
    float best = -1e9f;
    int bk = -1;
    const float ref = std::max(1.0f, ref_depth);
    for (int k = window; k + window < cols; ++k) {
        float in = 0;
        float outside = 0;
        for (int j = 0; j < window; ++j) {
            in += p.depth[static_cast<std::size_t>(k - j)];
            outside += p.depth[static_cast<std::size_t>(k + 1 + j)];
        }
        in /= static_cast<float>(window);
        outside /= static_cast<float>(window);
        const float dk = static_cast<float>(k) - predicted_k;
        const auto ku = static_cast<std::size_t>(k);
        const float cin = std::min(in, ref);
        const float drop = squared_drop ? (cin * std::abs(cin) - outside * std::abs(outside)) / ref
                                        : cin - outside;
        st[ku] = drop - prior * dk * dk;
        in_d[ku] = in;
        out_d[ku] = outside;
        if (st[ku] > best) {
            best = st[ku];
            bk = k;
        }
    }
    if (bk < 0) {
        return e;
    }
    const auto bu = static_cast<std::size_t>(bk);
    e.in_depth = in_d[bu];
    e.step = in_d[bu] - out_d[bu];
    int ek = bk;
    while (ek + 1 < cols && ek < bk + window &&
           p.depth[static_cast<std::size_t>(ek + 1)] > end_fraction * e.in_depth) {
        ++ek;
    }
    const float sub = ek == bk && bk > window && bk + window + 1 < cols
                              ? parabola_peak(st[bu - 1], best, st[bu + 1])
                              : 0.0f;
    e.last = ek;
    e.k = static_cast<float>(ek) + 0.5f + sub;
    e.valid = e.step > 0;
    return e;
}

}  // namespace tracker::detail
