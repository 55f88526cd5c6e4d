// SPDX-License-Identifier: MIT
// Eye stages: pupil energy search (4.3.1), eyebrow search and trace (4.3.2), eyelid edges (4.3.3).
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "stage_util.hpp"
#include "tracker/stages.hpp"

namespace tracker {
namespace {

// Lateral arc directions: +-50 degrees around horizontal, both sides. Lids cover the top and
// bottom of the iris, so only these arcs keep their edge when the eye is half closed (Fig. 6).
constexpr int kArcSamples = 5;
constexpr std::array<float, kArcSamples> kArcAngles = {-0.87f, -0.44f, 0.0f, 0.44f, 0.87f};
// Iris radius as a fraction of the inter-ocular distance: 5.5-6 mm of about 62 mm. Chosen on
// franck 0-2499: a wider range lets a blurred (compressed) eye pick the spread dark blob.
constexpr float kIrisRadiusMin = 0.09f;
constexpr float kIrisRadiusMax = 0.095f;

}  // namespace

PupilEnergyField::PupilEnergyField(const cv::Mat& gray, const PupilModel& m, cv::Rect centres)
    : gray_(gray),
      dark_weight_(m.dark_weight),
      reach_(static_cast<int>(std::ceil(m.radius + 2.5f))),
      disc_half_(std::max(1, static_cast<int>(std::lround(0.6f * m.radius)))) {
    static_assert(2 * kArcSamples == std::tuple_size_v<decltype(outer_)>);
    const auto tap = [](float x, float y) {
        const float fx = std::floor(x);
        const float fy = std::floor(y);
        return Tap{static_cast<int>(fx), static_cast<int>(fy), x - fx, y - fy};
    };
    std::size_t i = 0;
    for (const float a : kArcAngles) {
        const float ca = std::cos(a);
        const float sa = std::sin(a);
        for (const float side : {-1.0f, 1.0f}) {
            const float ux = side * ca;
            outer_[i] = tap(ux * (m.radius + 1.5f), sa * (m.radius + 1.5f));
            inner_[i] = tap(ux * (m.radius - 1.5f), sa * (m.radius - 1.5f));
            ++i;
        }
    }
    area_ = cv::Rect(centres.x - reach_, centres.y - reach_, centres.width + 2 * reach_,
                     centres.height + 2 * reach_) &
            cv::Rect(0, 0, gray.cols, gray.rows);
    if (!area_.empty()) {
        cv::integral(gray(area_), sums_, CV_32S);
    }
}

// The bilinear gray value at the tap's place, which lies inside the image for any centre that
// passes the bounds check (the arcs are within `reach` of it).
float PupilEnergyField::sample(const Tap& t, cv::Point c) const {
    const std::uint8_t* r0 = gray_.ptr<std::uint8_t>(c.y + t.dy) + c.x + t.dx;
    const std::uint8_t* r1 = r0 + gray_.step;
    const float top = static_cast<float>(r0[0]) * (1 - t.fx) + static_cast<float>(r0[1]) * t.fx;
    const float bot = static_cast<float>(r1[0]) * (1 - t.fx) + static_cast<float>(r1[1]) * t.fx;
    return top * (1 - t.fy) + bot * t.fy;
}

int PupilEnergyField::box_sum(int x, int y, int w, int h) const {
    x -= area_.x;
    y -= area_.y;
    return sums_.at<int>(y + h, x + w) - sums_.at<int>(y, x + w) - sums_.at<int>(y + h, x) +
           sums_.at<int>(y, x);
}

float PupilEnergyField::operator()(cv::Point c) const {
    const int reach = reach_;
    if (c.x - reach < 0 || c.y - reach < 0 || c.x + reach >= gray_.cols ||
        c.y + reach >= gray_.rows) {
        return -1e6f;
    }
    float edge = 0;
    for (std::size_t i = 0; i < outer_.size(); ++i) {
        edge += sample(outer_[i], c) - sample(inner_[i], c);
    }
    edge /= static_cast<float>(2 * kArcSamples);
    // Disc and surround means from small squares: the half-size 0.6 r square lies inside the iris.
    // Both lie within `reach` of the centre, so inside the image and the integral's area.
    const int h = disc_half_;
    const int side = 2 * h + 1;
    const float disc = static_cast<float>(box_sum(c.x - h, c.y - h, side, side)) /
                       static_cast<float>(side * side);
    const int wide = 2 * reach + 1;
    const float surround = static_cast<float>(box_sum(c.x - reach, c.y - h, wide, side)) /
                           static_cast<float>(wide * side);
    return edge + dark_weight_ * (surround - disc) * 2.0f;
}

float pupil_energy(const cv::Mat& gray, cv::Point c, const PupilModel& m) {
    return PupilEnergyField(gray, m, cv::Rect(c.x, c.y, 1, 1))(c);
}

PupilFit find_pupil(const cv::Mat& gray, cv::Point2f predicted, int radius, const PupilModel& m) {
    const cv::Point p0(static_cast<int>(std::lround(predicted.x)),
                       static_cast<int>(std::lround(predicted.y)));
    const int side = 2 * radius + 1;
    // Stack scratch: radius is small (search boxes are local), so a fixed upper bound suffices.
    constexpr int kMaxSide = 81;
    std::array<float, kMaxSide * kMaxSide> e{};
    const int s = std::min(side, kMaxSide);
    const int rr = s / 2;
    float best = -1e9f;
    int bx = 0;
    int by = 0;
    const PupilEnergyField energy(gray, m, cv::Rect(p0.x - rr, p0.y - rr, s, s));
    for (int dy = -rr; dy <= rr; ++dy) {
        for (int dx = -rr; dx <= rr; ++dx) {
            // A weak distance prior keeps the search on the eye when two dark spots compete.
            const float prior = 0.04f * static_cast<float>(dx * dx + dy * dy) /
                                static_cast<float>(std::max(1, rr));
            const float v = energy(p0 + cv::Point(dx, dy)) - prior;
            e[static_cast<std::size_t>((dy + rr) * s + dx + rr)] = v;
            if (v > best) {
                best = v;
                bx = dx;
                by = dy;
            }
        }
    }
    const auto at = [&](int dx, int dy) {
        return e[static_cast<std::size_t>((dy + rr) * s + dx + rr)];
    };
    float sx = 0;
    float sy = 0;
    if (bx > -rr && bx < rr) {
        sx = detail::parabola_peak(at(bx - 1, by), best, at(bx + 1, by));
    }
    if (by > -rr && by < rr) {
        sy = detail::parabola_peak(at(bx, by - 1), best, at(bx, by + 1));
    }
    PupilFit fit;
    fit.center =
            cv::Point2f(static_cast<float>(p0.x + bx) + sx, static_cast<float>(p0.y + by) + sy);
    fit.energy = best;
    fit.ratio = m.open_energy > 0 ? best / m.open_energy : 0;
    return fit;
}

PupilModel learn_pupil(const cv::Mat& gray, cv::Rect box, float iod, cv::Point2f* center_out) {
    PupilModel best_model;
    float best_norm = -1e9f;
    cv::Point2f best_center(static_cast<float>(box.x) + static_cast<float>(box.width) / 2.0f,
                            static_cast<float>(box.y) + static_cast<float>(box.height) / 2.0f);
    const float r0 = 0.5f * static_cast<float>(std::min(box.width, box.height));
    const int search = std::max(2, static_cast<int>(std::lround(0.5f * r0)));
    const cv::Point2f c0 = best_center;
    // The radius comes from the face's size, not the contrast alone: on a blurred (compressed,
    // defocused) eye the dark blob spreads and the widest circle would win.
    const float r_lo = std::max(2.0f, kIrisRadiusMin * iod);
    const float r_hi = std::max(r_lo, kIrisRadiusMax * iod);
    const float r_step = std::max(0.05f, (r_hi - r_lo) / 7.0f);
    for (float rad = r_lo; rad <= r_hi + 0.01f; rad += r_step) {
        PupilModel m;
        m.radius = rad;
        const PupilFit fit = find_pupil(gray, c0, search, m);
        // Larger circles see more contrast; normalise so the radius is not biased upward.
        const float norm = fit.energy * std::sqrt(m.radius);
        if (norm > best_norm) {
            best_norm = norm;
            best_model = m;
            best_center = fit.center;
        }
    }
    const cv::Point ci(static_cast<int>(std::lround(best_center.x)),
                       static_cast<int>(std::lround(best_center.y)));
    best_model.open_energy = std::max(1.0f, pupil_energy(gray, ci, best_model));
    if (center_out != nullptr) {
        *center_out = best_center;
    }
    return best_model;
}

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
