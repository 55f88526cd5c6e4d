// SPDX-License-Identifier: MIT
// Head pose (see head_pose.hpp): the neutral face's 3-D model, the per-frame rigid fit, and the
// pose taken out of a point's displacement.
#include "head/head_pose.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "faps/one_euro.hpp"

namespace tracker {

cv::Matx33d pose_rotation(double yaw, double pitch, double roll) {
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    const double cp = std::cos(pitch), sp = std::sin(pitch);
    const double cr = std::cos(roll), sr = std::sin(roll);
    const cv::Matx33d ry(cy, 0, sy, 0, 1, 0, -sy, 0, cy);
    const cv::Matx33d rx(1, 0, 0, 0, cp, -sp, 0, sp, cp);
    const cv::Matx33d rz(cr, -sr, 0, sr, cr, 0, 0, 0, 1);
    return ry * rx * rz;
}

}  // namespace tracker

namespace tracker::detail {
namespace {

using P = TrackedPoint;
constexpr std::size_t ix(P p) { return static_cast<std::size_t>(p); }
constexpr double kDeg = std::numbers::pi / 180.0;

// Huber threshold of a point's reprojection error, in ES0: a point off by more counts less.
constexpr double kHuberEs = 0.03;
// The angles' pull towards the last frame's pose: 1 rad costs an error of this (ES0) at a point.
constexpr double kPriorEs = 0.1;
// A fit whose weighted rms error exceeds this (ES0) does not explain the points: held.
constexpr double kMaxRmsEs = 0.08;
// Angles beyond this are not a head this tracker follows: held.
constexpr double kMaxAngleDeg = 50.0;
// One-euro smoothing of the FAP angles in frame units: cutoff (cycles per frame) at rest, and
// its rise per rad/frame of speed. 0.08 cycles per frame is 2 Hz at 25 frames/s.
constexpr double kMinCutoff = 0.08;
constexpr double kBeta = 6.0;
constexpr double kSpeedCutoff = 0.1;

// Smoothing factor per frame (dt = 1 frame).
double alpha(double cutoff) { return one_euro_alpha(cutoff, 1.0); }

std::array<double, 6> to_params(const HeadPose& p) {
    return {p.yaw_rad, p.pitch_rad, p.roll_rad, p.translation.x, p.translation.y, p.translation.z};
}

void from_params(const std::array<double, 6>& v, HeadPose& p) {
    p.yaw_rad = static_cast<float>(v[0]);
    p.pitch_rad = static_cast<float>(v[1]);
    p.roll_rad = static_cast<float>(v[2]);
    p.translation = cv::Point3f(static_cast<float>(v[3]), static_cast<float>(v[4]),
                                static_cast<float>(v[5]));
}

}  // namespace

double model_depth_es(TrackedPoint p) {
    // player_node's built-in head: z of each feature point minus the pupils' z, over ES0 (63 mm).
    switch (p) {
        case P::LeftPupil:
        case P::RightPupil:
        case P::LeftUpperLid:
        case P::RightUpperLid:
        case P::LeftLowerLid:
        case P::RightLowerLid:
            return 0.0;
        case P::LeftBrowInner:
        case P::RightBrowInner:
            return 0.248;
        case P::LeftBrowMiddle:
        case P::RightBrowMiddle:
            return 0.113;
        case P::LeftBrowOuter:
        case P::RightBrowOuter:
            return -0.178;
        case P::UpperLipOuter:
            return 0.316;
        case P::LowerLipOuter:
            return 0.332;
        case P::LeftLipCorner:
        case P::RightLipCorner:
            return 0.110;
        case P::UpperLipInner:
        case P::LowerLipInner:
            return 0.362;
        case P::NoseBase:
            // The tracker's nose base is the nose template's match: the template spans the
            // nostrils (the head's 9.15 is at 0.267) and the tip (9.3, 0.64), and moves with both,
            // so its depth depends on the nose's shape. Fitted on the head-pose closed loop, whose
            // clone has the person's own proportions: 0.24 (yaw error 2.7, pitch
            // 1.9 degrees; 0.35, fitted on the generic-shaped clone before, gives yaw 4.5; 0.2
            // gives pitch 4.0).
            return 0.24;
        case P::Chin:
            return -0.017;
    }
    return 0.0;
}

cv::Point2d pose_weight(TrackedPoint p) {
    switch (p) {
        case P::LeftPupil:
        case P::RightPupil:
        case P::NoseBase:
            return {1.0, 1.0};
        case P::LeftBrowInner:
        case P::RightBrowInner:
            return {0.2, 0.05};
        case P::LeftBrowOuter:
        case P::RightBrowOuter:
            return {0.1, 0.02};
        default:
            return {0.0, 0.0};
    }
}

HeadModel::HeadModel(const std::array<std::optional<cv::Point2f>, kNumTrackedPoints>& neutral,
                     double es0_px, double focal_px, cv::Point2d centre)
    : f_(focal_px), es0_(es0_px), c_(centre) {
    const auto& lp = neutral[ix(P::LeftPupil)];
    const auto& rp = neutral[ix(P::RightPupil)];
    if (!lp || !rp || !(es0_px > 0) || !(focal_px > 0)) {
        return;
    }
    const cv::Point2d c0 = 0.5 * (cv::Point2d(*lp) + cv::Point2d(*rp));
    // The neutral face is at depth f: one model pixel is one image pixel there.
    pivot_cam_ = cv::Point3d(c0.x - c_.x, c0.y - c_.y, f_);
    for (std::size_t i = 0; i < kNumTrackedPoints; ++i) {
        if (!neutral[i]) {
            continue;
        }
        const double z = model_depth_es(static_cast<P>(i)) * es0_;
        const double zc = f_ - z;
        const cv::Point3d pc((neutral[i]->x - c_.x) * zc / f_, (neutral[i]->y - c_.y) * zc / f_,
                             zc);
        m_[i] = cv::Point3d(pc.x - pivot_cam_.x, -(pc.y - pivot_cam_.y), z);
    }
    valid_ = true;
}

cv::Point2d HeadModel::project(const HeadPose& pose, const cv::Point3d& m) const {
    return project(pose_rotation(pose.yaw_rad, pose.pitch_rad, pose.roll_rad),
                   cv::Point3d(pose.translation), m);
}

cv::Point2d HeadModel::project(const cv::Matx33d& rot, const cv::Point3d& t,
                               const cv::Point3d& m) const {
    const cv::Vec3d q = rot * cv::Vec3d(m.x, m.y, m.z);
    const cv::Point3d pc(pivot_cam_.x + q[0] + t.x, pivot_cam_.y - q[1] - t.y,
                         pivot_cam_.z - q[2] - t.z);
    const double z = std::max(pc.z, 1e-3 * f_);
    return {c_.x + f_ * pc.x / z, c_.y + f_ * pc.y / z};
}

std::optional<cv::Point2d> HeadModel::face_displacement(const HeadPose& pose, TrackedPoint p,
                                                        cv::Point2f img) const {
    const auto& m = point(p);
    if (!valid_ || !m) {
        return std::nullopt;
    }
    // Newton on the 2x2 map d -> project(m + (d, 0)); the map is nearly linear, two steps suffice.
    cv::Point2d d(0, 0);
    constexpr double h = 0.5;  // px
    const cv::Matx33d rot = pose_rotation(pose.yaw_rad, pose.pitch_rad, pose.roll_rad);
    const cv::Point3d t(pose.translation);
    for (int it = 0; it < 2; ++it) {
        const cv::Point3d md(m->x + d.x, m->y + d.y, m->z);
        const cv::Point2d p0 = project(rot, t, md);
        const cv::Point2d px = project(rot, t, md + cv::Point3d(h, 0, 0));
        const cv::Point2d py = project(rot, t, md + cv::Point3d(0, h, 0));
        const cv::Matx22d j((px.x - p0.x) / h, (py.x - p0.x) / h, (px.y - p0.y) / h,
                            (py.y - p0.y) / h);
        const double det = j(0, 0) * j(1, 1) - j(0, 1) * j(1, 0);
        if (std::abs(det) < 1e-6) {
            return std::nullopt;  // the face plane seen edge-on
        }
        const cv::Vec2d e(img.x - p0.x, img.y - p0.y);
        const cv::Vec2d step = j.inv() * e;
        d += cv::Point2d(step[0], step[1]);
    }
    return d;
}

std::optional<HeadPose> HeadPoseEstimator::fit(const TrackResult& r, const HeadPose& start) const {
    if (!model_.valid() || r.state == TrackState::Lost) {
        return std::nullopt;
    }
    // A held feature is where it was predicted, not measured: fitting it would keep the pose.
    if (!r.point(P::LeftPupil) || !r.point(P::RightPupil) || !r.point(P::NoseBase) ||
        r.held_left_eye || r.held_right_eye) {
        return std::nullopt;
    }
    struct Obs {
        cv::Point3d m;
        cv::Point2d img;
        cv::Point2d w;
    };
    std::array<Obs, kNumTrackedPoints> obs{};
    std::size_t n = 0;
    for (const P p : tracked_points()) {
        const cv::Point2d w = pose_weight(p);
        const auto& img = r.point(p);
        const auto& m = model_.point(p);
        const bool brow = p == P::LeftBrowInner || p == P::RightBrowInner ||
                          p == P::LeftBrowOuter || p == P::RightBrowOuter;
        if ((w.x <= 0 && w.y <= 0) || !img || !m || (brow && r.held_brows)) {
            continue;
        }
        obs[n++] = {*m, cv::Point2d(*img), w};
    }
    const double huber = kHuberEs * model_.es0();
    // The pupils and the nose alone (6 numbers for 6 unknowns) fit almost any pose exactly, so the
    // angles also pay for leaving the last frame's: 1 rad costs what an error of 0.1 ES0 at one
    // point does. It steers the directions the points leave open (the brows held), little else.
    const double prior = kPriorEs * kPriorEs * model_.es0() * model_.es0();
    const std::array<double, 6> x0 = to_params(start);
    std::array<double, 6> x = to_params(start);
    HeadPose pose = start;
    const auto residuals = [&](const std::array<double, 6>& v, std::array<cv::Point2d, 20>& res) {
        const cv::Matx33d rot = pose_rotation(v[0], v[1], v[2]);
        const cv::Point3d t(v[3], v[4], v[5]);
        for (std::size_t i = 0; i < n; ++i) {
            res[i] = model_.project(rot, t, obs[i].m) - obs[i].img;
        }
    };
    std::array<cv::Point2d, 20> res{};
    std::array<std::array<cv::Point2d, 20>, 6> dres{};
    double rms = 0;
    constexpr std::array<double, 6> kStep = {1e-4, 1e-4, 1e-4, 1e-2, 1e-2, 1e-2};
    for (int it = 0; it < 10; ++it) {
        residuals(x, res);
        // Huber weights from this iteration's errors.
        std::array<double, 20> hw{};
        double sw = 0, se = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const double e = std::hypot(res[i].x, res[i].y);
            hw[i] = e <= huber ? 1.0 : huber / e;
            sw += obs[i].w.x + obs[i].w.y;
            se += obs[i].w.x * res[i].x * res[i].x + obs[i].w.y * res[i].y * res[i].y;
        }
        rms = std::sqrt(se / std::max(sw, 1e-9));
        for (std::size_t k = 0; k < 6; ++k) {
            std::array<double, 6> xk = x;
            xk[k] += kStep[k];
            residuals(xk, dres[k]);
        }
        cv::Matx<double, 6, 6> a = cv::Matx<double, 6, 6>::zeros();
        cv::Vec<double, 6> b = cv::Vec<double, 6>::all(0);
        for (std::size_t i = 0; i < n; ++i) {
            std::array<double, 6> jx{}, jy{};
            for (std::size_t k = 0; k < 6; ++k) {
                jx[k] = (dres[k][i].x - res[i].x) / kStep[k];
                jy[k] = (dres[k][i].y - res[i].y) / kStep[k];
            }
            const double wx = obs[i].w.x * hw[i];
            const double wy = obs[i].w.y * hw[i];
            for (std::size_t k = 0; k < 6; ++k) {
                b(static_cast<int>(k)) -= wx * jx[k] * res[i].x + wy * jy[k] * res[i].y;
                for (std::size_t l = 0; l < 6; ++l) {
                    a(static_cast<int>(k), static_cast<int>(l)) +=
                            wx * jx[k] * jx[l] + wy * jy[k] * jy[l];
                }
            }
        }
        for (int k = 0; k < 3; ++k) {
            a(k, k) += prior;
            b(k) += prior * (x0[static_cast<std::size_t>(k)] - x[static_cast<std::size_t>(k)]);
        }
        for (int k = 0; k < 6; ++k) {
            a(k, k) += 1e-9 + 1e-6 * a(k, k);  // Levenberg damping against a flat direction
        }
        cv::Vec<double, 6> dx;
        if (!cv::solve(a, b, dx, cv::DECOMP_CHOLESKY)) {
            return std::nullopt;
        }
        double size = 0;
        for (std::size_t k = 0; k < 6; ++k) {
            x[k] += dx(static_cast<int>(k));
            size = std::max(size, std::abs(dx(static_cast<int>(k))) / (k < 3 ? 1.0 : 100.0));
        }
        if (size < 1e-6) {
            break;
        }
    }
    from_params(x, pose);
    pose.residual_px = static_cast<float>(rms);
    pose.state = HeadPoseState::Measured;
    return pose;
}

HeadPose HeadPoseEstimator::update(const TrackResult& r) {
    if (!model_.valid() || r.state == TrackState::Lost) {
        reset();
        return HeadPose{};
    }
    const auto held = [&] {
        if (!have_) {
            return HeadPose{};
        }
        HeadPose h = last_;
        h.state = HeadPoseState::Held;
        return h;
    };
    const auto raw = fit(r, have_ ? last_raw_ : HeadPose{});
    if (!raw) {
        return held();
    }
    const double lim = kMaxAngleDeg * kDeg;
    if (raw->residual_px > kMaxRmsEs * model_.es0() || std::abs(raw->yaw_rad) > lim ||
        std::abs(raw->pitch_rad) > lim || std::abs(raw->roll_rad) > lim) {
        return held();
    }
    const HeadPose prev_raw = last_raw_;
    last_raw_ = *raw;
    HeadPose out = *raw;
    // The FAP angles are smoothed; the pose the other points are measured against stays this
    // frame's own fit (a lagging pose turned head motion into eye and lip motion).
    const std::array<double, 3> now = {raw->yaw_rad, raw->pitch_rad, raw->roll_rad};
    std::array<double, 3> sm = now;
    if (have_) {
        const std::array<double, 3> prev = {last_.smooth_yaw_rad, last_.smooth_pitch_rad,
                                            last_.smooth_roll_rad};
        const std::array<double, 3> before = {prev_raw.yaw_rad, prev_raw.pitch_rad,
                                              prev_raw.roll_rad};
        for (std::size_t k = 0; k < 3; ++k) {
            speed_[k] += alpha(kSpeedCutoff) * ((now[k] - before[k]) - speed_[k]);
            sm[k] = prev[k] + alpha(kMinCutoff + kBeta * std::abs(speed_[k])) * (now[k] - prev[k]);
        }
    }
    out.smooth_yaw_rad = static_cast<float>(sm[0]);
    out.smooth_pitch_rad = static_cast<float>(sm[1]);
    out.smooth_roll_rad = static_cast<float>(sm[2]);
    out.state = HeadPoseState::Measured;
    out.residual_px = raw->residual_px;
    const double yaw_deg = out.smooth_yaw_rad / kDeg;
    out.left_hidden = yaw_deg > kMaxFollowYawDeg;
    out.right_hidden = yaw_deg < -kMaxFollowYawDeg;
    out.eyes_covered = std::abs(out.smooth_pitch_rad / kDeg) > kMaxFollowPitchDeg;
    last_ = out;
    have_ = true;
    return out;
}

void HeadPoseEstimator::reset() {
    have_ = false;
    last_ = HeadPose{};
    last_raw_ = HeadPose{};
    speed_ = {};
}

}  // namespace tracker::detail
