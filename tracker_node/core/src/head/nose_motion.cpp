// SPDX-License-Identifier: MIT
// Global motion by nose template matching (4.1) and the plausibility limits of the data check.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "pixel_probes.hpp"
#include "tracker/stages.hpp"

namespace tracker {

TemplateMatch match_template_near(const cv::Mat& gray, const cv::Mat& templ,
                                  cv::Point2f predicted_top_left, int radius, cv::Mat& score_buf) {
    TemplateMatch out;
    const int px = static_cast<int>(std::lround(predicted_top_left.x));
    const int py = static_cast<int>(std::lround(predicted_top_left.y));
    cv::Rect win(px - radius, py - radius, templ.cols + 2 * radius, templ.rows + 2 * radius);
    win &= cv::Rect(0, 0, gray.cols, gray.rows);
    if (templ.empty() || win.width < templ.cols || win.height < templ.rows) {
        return out;
    }
    cv::matchTemplate(gray(win), templ, score_buf, cv::TM_CCOEFF_NORMED);
    double max_v = 0;
    cv::Point max_p;
    cv::minMaxLoc(score_buf, nullptr, &max_v, nullptr, &max_p);
    const auto s = [&](int x, int y) { return score_buf.at<float>(y, x); };
    float sx = 0;
    float sy = 0;
    if (max_p.x > 0 && max_p.x + 1 < score_buf.cols) {
        sx = detail::parabola_peak(s(max_p.x - 1, max_p.y), s(max_p.x, max_p.y),
                                   s(max_p.x + 1, max_p.y));
    }
    if (max_p.y > 0 && max_p.y + 1 < score_buf.rows) {
        sy = detail::parabola_peak(s(max_p.x, max_p.y - 1), s(max_p.x, max_p.y),
                                   s(max_p.x, max_p.y + 1));
    }
    out.top_left = {static_cast<float>(win.x + max_p.x) + sx,
                    static_cast<float>(win.y + max_p.y) + sy};
    out.score = static_cast<float>(max_v);
    return out;
}

bool plausible(cv::Point2f d, cv::Point2f step, const MotionLimits& lim) {
    return d.x >= lim.min_dx && d.x <= lim.max_dx && d.y >= lim.min_dy && d.y <= lim.max_dy &&
           std::hypot(step.x, step.y) <= lim.max_step;
}

}  // namespace tracker
