// SPDX-License-Identifier: MIT
// Global motion by nose template matching (4.1) and the plausibility limits of the data check.
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "pixel_probes.hpp"
#include "tracker/stages.hpp"

namespace tracker {

namespace {

// The peak of the score less the prior's cost; `origin` is the score map's top-left in the image.
cv::Point peak_under_prior(const cv::Mat& score, const MatchPrior& prior, cv::Point origin,
                           int radius) {
    const cv::Point2f o(static_cast<float>(origin.x), static_cast<float>(origin.y));
    const cv::Point2f near = prior.top_left - o;
    const std::optional<cv::Point2f> also =
            prior.also_top_left ? std::optional<cv::Point2f>(*prior.also_top_left - o)
                                : std::nullopt;
    const float per_px2 = prior.cost / static_cast<float>(std::max(1, radius * radius));
    const auto d2 = [](cv::Point2f a, float x, float y) {
        return (x - a.x) * (x - a.x) + (y - a.y) * (y - a.y);
    };
    float best = -std::numeric_limits<float>::infinity();
    cv::Point best_p;
    for (int y = 0; y < score.rows; ++y) {
        const float* row = score.ptr<float>(y);
        const float fy = static_cast<float>(y);
        for (int x = 0; x < score.cols; ++x) {
            const float fx = static_cast<float>(x);
            const float dist2 =
                    also ? std::min(d2(near, fx, fy), d2(*also, fx, fy)) : d2(near, fx, fy);
            const float v = row[x] - per_px2 * dist2;
            if (v > best) {
                best = v;
                best_p = {x, y};
            }
        }
    }
    return best_p;
}

}  // namespace

TemplateMatch match_template_near(const cv::Mat& gray, const cv::Mat& templ,
                                  cv::Point2f predicted_top_left, int radius, cv::Mat& score_buf) {
    return match_template_near(gray, templ, predicted_top_left, radius, score_buf, MatchPrior{});
}

TemplateMatch match_template_near(const cv::Mat& gray, const cv::Mat& templ,
                                  cv::Point2f predicted_top_left, int radius, cv::Mat& score_buf,
                                  const MatchPrior& prior) {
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
    if (prior.cost > 0) {
        max_p = peak_under_prior(score_buf, prior, win.tl(), radius);
        max_v = score_buf.at<float>(max_p);
    } else {
        cv::minMaxLoc(score_buf, nullptr, &max_v, nullptr, &max_p);
    }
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
