// SPDX-License-Identifier: MIT
// Pupil stage (4.3.1): the iris-and-pupil energy over lateral arcs, its search and its model.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "pixel_probes.hpp"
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

}  // namespace tracker
