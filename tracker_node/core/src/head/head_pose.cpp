// SPDX-License-Identifier: MIT
// Head pose (see head_pose.hpp): the neutral face's 3-D model, the per-frame rigid fit, and the
// pose taken out of a point's displacement.
#include "head/head_pose.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "faps/one_euro.hpp"
#include "mirror_axis.hpp"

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

// Depth of the nose tip's patch centre (ES0 in front of the pupils). The patch follows the tip's
// shading and the nostrils' tops, between the head's 9.3 (0.64) and 9.15 (0.27); tuned on
// franck 0-2499 against the pose reference (0.55: yaw r 0.91, 0.45: 0.94) and the head-pose
// closed loop (0.55 overshoots the clone's yaw by a third; 0.45 is within 3 degrees).
constexpr double kNoseTipDepthEs = 0.45;
// The iris's plane (see model_depth_es).
constexpr double kIrisDepthEs = -0.06;
// Huber threshold of a point's reprojection error, in ES0: a point off by more counts less.
constexpr double kHuberEs = 0.03;
// The angles' pull towards the last frame's pose: 1 rad costs an error of this (ES0) at a point.
constexpr double kPriorEs = 0.1;
// A fit whose rms error exceeds this (ES0) does not explain the points: held.
constexpr double kMaxRmsEs = 0.08;
// All rigid points fitted with an rms error above this (ES0): one of them is tried left out; a
// fit without it is taken when its error is under this share of the fit with all, and the point
// left out is this many times its error away.
constexpr double kOutlierRmsEs = 0.02;
constexpr double kOutlierGain = 0.6;
constexpr double kOutlierRatio = 4.0;
// The pupils' weight in the pose fit against a rigid point's 1.
constexpr double kPupilWeight = 0.1;
// An eye corner whose displacement under the pose exceeds this (ES0) is not used for the gaze;
// a gaze beyond this many degrees is no measurement.
constexpr double kCornerAgreeEs = 0.04;
constexpr double kMaxGazeDeg = 30.0;
// Yaw (degrees) beyond which the far eye's gaze is the near eye's.
constexpr double kFarEyeYawDeg = 15.0;
// A neutral face turned further than this from the camera is not what the paper's init asks
// for; the measured turn is clamped to it.
constexpr double kMaxNeutralYawDeg = 25.0;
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
            // What the tracker finds is the iris's dark disc, in the iris's plane about 4 mm
            // behind the cornea's apex (the head's 3.5 / 3.6). Fitted on the head-pose closed
            // loop: -0.06 takes the head's turn out of the eyeballs (0 left 40 % of it there).
            return kIrisDepthEs;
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

double nose_tip_depth_es() {
    // The patch's centre, between the tip (9.3, 0.64) and the nostrils' tops.
    return kNoseTipDepthEs;
}

double model_depth_es(EyeCorner c) {
    // player_node's built-in head: 3.11 / 3.8 and 3.7 / 3.12 against the pupils' z, over ES0.
    switch (c) {
        case EyeCorner::LeftInner:
        case EyeCorner::RightInner:
            return 0.118;
        case EyeCorner::LeftOuter:
        case EyeCorner::RightOuter:
            return -0.073;
    }
    return 0.0;
}

double measure_neutral_yaw(const cv::Mat& gray, cv::Point2f left_pupil, cv::Point2f right_pupil,
                           cv::Point2f left_outer_corner, cv::Point2f right_outer_corner) {
    const cv::Point2f eyes_apart = left_pupil - right_pupil;
    const cv::Point2f corners_apart = left_outer_corner - right_outer_corner;
    const float d = std::hypot(eyes_apart.x, eyes_apart.y);
    const float corners = std::hypot(corners_apart.x, corners_apart.y);
    if (gray.empty() || !(d > 4) || !(corners > d)) {
        return 0;
    }
    // The eye line from the outer corners (a glance moves the pupils, not the corners).
    const cv::Point2f u = corners_apart / corners;
    const cv::Point2f v(-u.y, u.x);
    const cv::Point2f mid = 0.5f * (left_pupil + right_pupil);
    // The eyes, lids and the brows' lower edges; then the nose from its bridge's lower half to
    // the nostrils.
    const auto axis_of = [&](float top, float bottom, float half_width) {
        return mirror_axis(gray, mid, u, v, d,
                           {.top = top,
                            .bottom = bottom,
                            .half_width = half_width,
                            .max_offset = 0.15f,
                            .scale = 120,
                            .blur = 3,
                            .both_gradients = true,
                            .subpixel = true});
    };
    const MirrorAxis eyes = axis_of(-0.25f, 0.2f, 0.8f);
    const MirrorAxis nose = axis_of(0.3f, 0.75f, 0.35f);
    if (!eyes.inside || !nose.inside) {
        return 0;
    }
    // The nose band's depth in front of the eyes' band: its tip and base against the corners.
    const double lever =
            0.5 * (nose_tip_depth_es() + model_depth_es(P::NoseBase)) -
            0.5 * (model_depth_es(EyeCorner::LeftInner) + model_depth_es(EyeCorner::LeftOuter));
    const double s = std::clamp((nose.offset - eyes.offset) / lever, -1.0, 1.0);
    return std::clamp(std::asin(s), -kMaxNeutralYawDeg * kDeg, kMaxNeutralYawDeg * kDeg);
}

HeadModel::HeadModel(const std::array<std::optional<cv::Point2f>, kNumTrackedPoints>& neutral,
                     const EyeCornerArray& neutral_corners,
                     const std::optional<cv::Point2f>& neutral_nose_tip, double es0_px,
                     double focal_px, cv::Point2d centre, double neutral_yaw_rad)
    : f_(focal_px), es0_(es0_px), yaw0_(neutral_yaw_rad), c_(centre) {
    const auto& lp = neutral[ix(P::LeftPupil)];
    const auto& rp = neutral[ix(P::RightPupil)];
    if (!lp || !rp || !(es0_px > 0) || !(focal_px > 0)) {
        return;
    }
    const cv::Point2d c0 = 0.5 * (cv::Point2d(*lp) + cv::Point2d(*rp));
    // The neutral face is at depth f: one model pixel is one image pixel there.
    pivot_cam_ = cv::Point3d(c0.x - c_.x, c0.y - c_.y, f_);
    // Back-projected to its generic depth along the face's normal (turned by the neutral's own
    // yaw), a point's model position reprojects onto itself. Along the camera's axis instead, a
    // neutral turned 10 degrees shears the model by its width times sin 10: franck's pitch error
    // then grew with the yaw, -2.4 to -7.6 degrees against the annotation's reference.
    const cv::Point2d normal(std::sin(yaw0_), std::cos(yaw0_));  // (x, z), face axes
    const auto model_point = [&](cv::Point2f img, double depth_es) {
        const double depth = depth_es * es0_;
        // The ray through the pixel, at camera depth zc: (u zc, v zc, zc). In face axes the
        // point is (u zc - pivot.x, -(v zc - pivot.y), f - zc); its depth along the normal must
        // be `depth`.
        const double u = (img.x - c_.x) / f_, v = (img.y - c_.y) / f_;
        const double zc =
                (depth - normal.y * f_ + normal.x * pivot_cam_.x) / (normal.x * u - normal.y);
        return cv::Point3d(u * zc - pivot_cam_.x, -(v * zc - pivot_cam_.y), f_ - zc);
    };
    for (std::size_t i = 0; i < kNumTrackedPoints; ++i) {
        if (neutral[i]) {
            m_[i] = model_point(*neutral[i], model_depth_es(static_cast<P>(i)));
        }
    }
    for (std::size_t i = 0; i < kNumEyeCorners; ++i) {
        if (neutral_corners[i]) {
            corners_[i] =
                    model_point(*neutral_corners[i], model_depth_es(static_cast<EyeCorner>(i)));
        }
    }
    if (neutral_nose_tip) {
        nose_tip_ = model_point(*neutral_nose_tip, nose_tip_depth_es());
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
    return face_displacement(pose, *m, img);
}

std::optional<cv::Point2d> HeadModel::face_displacement(const HeadPose& pose, const cv::Point3d& m0,
                                                        cv::Point2f img) const {
    if (!valid_) {
        return std::nullopt;
    }
    const cv::Point3d* m = &m0;  // the Newton steps below move from the model point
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

namespace {

// One rigid point of a frame: its model position and where the frame shows it.
struct RigidObservation {
    cv::Point3d m;
    cv::Point2d img;
    double w = 1;  // weight
};

// Gauss-Newton (Huber-weighted, Levenberg-damped) on the reprojection error of n points.
std::optional<HeadPose> fit_points(const HeadModel& model, const RigidObservation* obs,
                                   std::size_t n, const HeadPose& start) {
    const double huber = kHuberEs * model.es0();
    // Four points fit the pose with little to spare, so the angles also pay for leaving the last
    // frame's: 1 rad costs what an error of 0.1 ES0 at one point does. It steers the directions
    // the points leave open (a corner not matched), little else.
    const double prior = kPriorEs * kPriorEs * model.es0() * model.es0();
    const std::array<double, 6> x0 = to_params(start);
    std::array<double, 6> x = to_params(start);
    HeadPose pose = start;
    const auto residuals = [&](const std::array<double, 6>& v, std::array<cv::Point2d, 20>& res) {
        const cv::Matx33d rot = pose_rotation(v[0], v[1], v[2]);
        const cv::Point3d t(v[3], v[4], v[5]);
        for (std::size_t i = 0; i < n; ++i) {
            res[i] = model.project(rot, t, obs[i].m) - obs[i].img;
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
            hw[i] = obs[i].w * (e <= huber ? 1.0 : huber / e);
            sw += 2 * obs[i].w;
            se += obs[i].w * (res[i].x * res[i].x + res[i].y * res[i].y);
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
            const double w = hw[i];
            for (std::size_t k = 0; k < 6; ++k) {
                b(static_cast<int>(k)) -= w * (jx[k] * res[i].x + jy[k] * res[i].y);
                for (std::size_t l = 0; l < 6; ++l) {
                    a(static_cast<int>(k), static_cast<int>(l)) +=
                            w * (jx[k] * jx[l] + jy[k] * jy[l]);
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

}  // namespace

std::optional<HeadPose> HeadPoseEstimator::fit(const TrackResult& r, const HeadPose& start) const {
    if (!model_.valid() || r.state == TrackState::Lost) {
        return std::nullopt;
    }
    // The rigid points: the nose base and at least three eye corners (eight numbers or more for
    // six unknowns; the nose in front of the corners is what shows pitch and yaw).
    std::array<RigidObservation, kNumEyeCorners + 4> all{};
    std::size_t n_all = 0;
    const auto& nose_img = r.point(P::NoseBase);
    const auto& nose_m = model_.point(P::NoseBase);
    if (!nose_img || !nose_m) {
        return std::nullopt;
    }
    all[n_all++] = {*nose_m, cv::Point2d(*nose_img)};
    if (r.nose_tip && model_.nose_tip()) {
        all[n_all++] = {*model_.nose_tip(), cv::Point2d(*r.nose_tip)};
    }
    for (std::size_t i = 0; i < kNumEyeCorners; ++i) {
        const auto& img = r.eye_corners[i];
        const auto& m = model_.point(static_cast<EyeCorner>(i));
        if (img && m) {
            all[n_all++] = {*m, cv::Point2d(*img)};
        }
    }
    if (n_all < 4) {
        return std::nullopt;
    }
    // The pupils too, weakly: a glance moves both alike, so their line is a steady measure of
    // roll where the corners slide (a face leaning back, a low-resolution eye), and at a tenth of
    // a corner's weight a glance barely moves the head (closed loop with glancing eyes: head yaw
    // r 0.97, the eyeballs 0.81-0.94; cap13's transfer roll r 0.62 without them, 0.97 with).
    const std::size_t n_rigid = n_all;
    if (!r.held_left_eye && !r.held_right_eye) {
        for (const P p : {P::LeftPupil, P::RightPupil}) {
            if (r.point(p) && model_.point(p)) {
                all[n_all++] = {*model_.point(p), cv::Point2d(*r.point(p)), kPupilWeight};
            }
        }
    }
    std::optional<HeadPose> best = fit_points(model_, all.data(), n_all, start);
    // All of them not explained: one point may be off (a hand, a squint's fold taken for a
    // corner). A fit without it is taken only when it explains the rest far better and the point
    // left out lies far from where that fit puts it: fewer points always fit with less error, and
    // a lower error alone would pick the other pose of a near-flat set of points.
    if (best && n_rigid >= 5 && best->residual_px > kOutlierRmsEs * model_.es0()) {
        double best_ratio = kOutlierRatio;
        std::optional<HeadPose> without;
        for (std::size_t skip = 1; skip < n_rigid; ++skip) {
            std::array<RigidObservation, kNumEyeCorners + 3> rest{};
            std::size_t n = 0;
            for (std::size_t i = 0; i < n_all; ++i) {
                if (i != skip) {
                    rest[n++] = all[i];
                }
            }
            const auto f = fit_points(model_, rest.data(), n, start);
            if (!f || f->residual_px > kOutlierGain * best->residual_px) {
                continue;
            }
            const cv::Point2d e = model_.project(*f, all[skip].m) - all[skip].img;
            const double ratio =
                    std::hypot(e.x, e.y) / std::max<double>(f->residual_px, 0.005 * model_.es0());
            if (ratio > best_ratio) {
                best_ratio = ratio;
                without = f;
            }
        }
        if (without) {
            best = without;
        }
    }
    return best;
}

std::array<std::optional<cv::Point2f>, 2> HeadPoseEstimator::gaze(const TrackResult& r,
                                                                  const HeadPose& pose) const {
    std::array<std::optional<cv::Point2f>, 2> out{};
    if (!model_.valid() || pose.state == HeadPoseState::None || pose.eyes_covered) {
        return out;
    }
    // The pupil's displacement in the face plane less its eye corners' (what the pose left of the
    // corners' motion), over an eyeball radius of 0.19 ES0 (12 mm against a 63 mm eye
    // separation), gives the eye's rotation.
    const double eyeball_r = 0.19 * model_.es0();
    struct Eye {
        P pupil;
        EyeCorner a, b;
        bool held;
    };
    const std::array<Eye, 2> eyes = {
            {{P::LeftPupil, EyeCorner::LeftOuter, EyeCorner::LeftInner, r.held_left_eye},
             {P::RightPupil, EyeCorner::RightInner, EyeCorner::RightOuter, r.held_right_eye}}};
    for (std::size_t e = 0; e < eyes.size(); ++e) {
        const Eye& eye = eyes[e];
        const auto& pupil = r.point(eye.pupil);
        const bool hidden = e == 0 ? pose.left_hidden : pose.right_hidden;
        if (eye.held || hidden || !pupil) {
            continue;
        }
        const auto dp = model_.face_displacement(pose, eye.pupil, *pupil);
        if (!dp) {
            continue;
        }
        // The eye's corners that the pose explains (a corner the fit left far off is not where
        // the eye is); without either, the pupil against the pose alone.
        cv::Point2d ref(0, 0);
        int n = 0;
        for (const EyeCorner c : {eye.a, eye.b}) {
            const auto& img = r.eye_corners[static_cast<std::size_t>(c)];
            const auto& m = model_.point(c);
            if (!img || !m) {
                continue;
            }
            const auto d = model_.face_displacement(pose, *m, *img);
            if (d && std::hypot(d->x, d->y) <= kCornerAgreeEs * model_.es0()) {
                ref += *d;
                ++n;
            }
        }
        const cv::Point2d d = *dp - (n > 0 ? ref / n : ref);
        const double yaw = std::atan2(d.x, eyeball_r);
        const double pitch = std::atan2(-d.y, eyeball_r);
        // Further than an eye turns in conversation (beyond it the head turns; an avatar's look
        // shapes end there too): the pupil is not where the tracker put it.
        if (std::abs(yaw) > kMaxGazeDeg * kDeg || std::abs(pitch) > kMaxGazeDeg * kDeg) {
            continue;
        }
        out[e] = cv::Point2f(static_cast<float>(yaw), static_cast<float>(pitch));
    }
    // Turned away beyond 15 degrees, the far eye is foreshortened against the nose and its pupil
    // slides towards the corner the tracker sees best: it looks where the near eye looks (the
    // eyes turn together).
    const double yaw_deg = pose.yaw_rad / kDeg;
    if (yaw_deg > kFarEyeYawDeg && out[1]) {
        out[0] = out[1];
    } else if (yaw_deg < -kFarEyeYawDeg && out[0]) {
        out[1] = out[0];
    }
    return out;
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
