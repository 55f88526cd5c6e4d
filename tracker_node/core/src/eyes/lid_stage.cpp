// SPDX-License-Identifier: MIT
// Eyelid stage (4.3.3): the upper and lower lid edges and the lash line over the pupil.
#include <algorithm>
#include <array>
#include <cmath>

#include "pixel_probes.hpp"
#include "tracker/stages.hpp"

namespace tracker {

LidFit find_eyelids(const cv::Mat& gray, float x, float upper_min_y, float upper_max_y,
                    float lower_min_y, float lower_max_y) {
    LidFit fit;
    const auto strongest = [&](float a, float b, float sign, float& strength) {
        float best = -1e9f;
        float best_y = 0.5f * (a + b);
        std::array<float, 128> g{};
        const int ia = static_cast<int>(std::floor(a));
        const int n = std::clamp(static_cast<int>(std::ceil(b)) - ia + 1, 0, 128);
        for (int i = 0; i < n; ++i) {
            const float yy = static_cast<float>(ia + i);
            g[static_cast<std::size_t>(i)] = sign * (detail::column_mean(gray, x, yy + 1, 1) -
                                                     detail::column_mean(gray, x, yy - 1, 1));
        }
        int bi = -1;
        for (int i = 0; i < n; ++i) {
            if (g[static_cast<std::size_t>(i)] > best) {
                best = g[static_cast<std::size_t>(i)];
                bi = i;
            }
        }
        if (bi >= 0) {
            const float sub =
                    (bi > 0 && bi + 1 < n)
                            ? detail::parabola_peak(g[static_cast<std::size_t>(bi - 1)], best,
                                                    g[static_cast<std::size_t>(bi + 1)])
                            : 0.0f;
            best_y = static_cast<float>(ia + bi) + sub;
        }
        strength = best;
        return best_y;
    };
    // Upper lid: lid skin above (bright) over the iris/sclera shadow below.
    fit.upper_y = strongest(upper_min_y, upper_max_y, -1.0f, fit.upper_strength);
    // Lower lid: dark iris above, brighter lower lid skin below.
    fit.lower_y = strongest(lower_min_y, lower_max_y, 1.0f, fit.lower_strength);
    return fit;
}

float find_lash_line(const cv::Mat& gray, float x, float y0, float y1) {
    float best = 1e9f;
    float best_y = 0.5f * (y0 + y1);
    for (float y = std::floor(y0); y <= y1; y += 1) {
        const float v = detail::column_mean(gray, x, y, 2);
        if (v < best) {
            best = v;
            best_y = y;
        }
    }
    return best_y;
}

}  // namespace tracker
