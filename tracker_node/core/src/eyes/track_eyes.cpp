// SPDX-License-Identifier: MIT
// The eyes: pupils (4.3.1) with their data check (4.3.4), brows (4.3.2) and lids (4.3.3), per side.
#include <algorithm>
#include <cmath>

#include "face_tracker_state.hpp"

namespace tracker {

namespace {

using detail::EyeReading;
using detail::idx;
using detail::kSides;
using detail::norm;
using detail::P;

// Brow ends: prior width (IOD) towards the predicted ends, and the fading-ridge fraction.
constexpr float kBrowPrior = 0.2f;
constexpr float kBrowEndFraction = 0.5f;
constexpr float kBrowMidFromEnds = 0.5f;  // share of the brow centre's x taken from the ends
constexpr float kBrowReach = 1.2f;        // search reach against the neutral brow half-lengths
// A pupil energy below this share of its open value is a closed eye.
constexpr float kOpenRatio = 0.35f;
// How far the lids move from their neutral place in the head, in pupil radii (about half the
// neutral lid gap): a lower lid rises in a squint or a smile and hardly drops; an
// upper lid opens a little (wide eyes) and closes all the way. Beyond that the edge found is a
// crease under a squinting eye, the brow's shadow or the closing upper lid (a blink's lower lid
// "dropped" half an iris and opened the avatar's eye; a lower lid read 0.6 IRISD up closed it).
constexpr float kLowerLidRise = 0.8f;
constexpr float kUpperLidRaise = 0.6f;
constexpr float kLowerLidDrop = 0.5f;

}  // namespace

// Brow, then lids, between the brow and under the pupil.
void FaceTracker::Impl::learn_eye(Side s, cv::Point2f pupil, PointArray& pts) {
    const cv::Mat& g = work;
    const detail::EyeIds& id = detail::eye_ids(s);
    detail::EyeModel& eye = eyes[s];
    const cv::Rect bb = to_work(s == detail::kLeft ? boxes.left_brow : boxes.right_brow);
    const float r = eye.pupil.radius;
    const int inner_dir = detail::inner_dir(s);
    const float top = static_cast<float>(bb.y) - 0.15f * iod0;
    const float bottom = std::min(static_cast<float>(bb.br().y) + 0.1f * iod0, pupil.y - 1.6f * r);
    BrowFit bf = find_brow(g, detail::center(bb).x, top, bottom, inner_dir, 0.38f * iod0,
                           0.5f * iod0, kBrowEndFraction);
    if (!bf.valid) {
        const cv::Point2f c = detail::center(bb);
        bf.middle = c;
        bf.inner = c + cv::Point2f(static_cast<float>(inner_dir) * 0.2f * iod0, 0);
        bf.outer = c - cv::Point2f(static_cast<float>(inner_dir) * 0.25f * iod0, 0);
    }
    eye.brow_len_inner = std::abs(bf.inner.x - bf.middle.x);
    eye.brow_mid_off = bf.middle.x - 0.5f * (bf.inner.x + bf.outer.x);
    eye.brow_len_outer = std::abs(bf.outer.x - bf.middle.x);
    pts[idx(id.brow_inner)] = bf.inner;
    pts[idx(id.brow_middle)] = bf.middle;
    pts[idx(id.brow_outer)] = bf.outer;
    const LidFit lf = find_eyelids(g, pupil.x, std::max(bf.middle.y + 2, pupil.y - 2.2f * r),
                                   pupil.y - 0.2f * r, pupil.y + 0.3f * r, pupil.y + 2.0f * r);
    pts[idx(id.upper_lid)] = cv::Point2f(pupil.x, lf.upper_y);
    pts[idx(id.lower_lid)] = cv::Point2f(pupil.x, lf.lower_y);
}

std::array<EyeReading, 2> FaceTracker::Impl::measure_pupils(PointArray& pts, TrackResult& r) {
    const cv::Mat& g = work;
    const float iod = iod0 * scale;
    std::array<EyeReading, 2> eye;
    const auto pupil_id = [](Side s) { return detail::eye_ids(s).pupil; };
    const int rp = std::max(3, static_cast<int>(std::lround(0.14f * iod * opt.search_scale)));
    for (const Side s : kSides) {
        eye[s].fit = find_pupil(g, pred0(pupil_id(s)), rp, eyes[s].pupil);
        eye[s].open = eye[s].fit.ratio > kOpenRatio;
    }
    const MotionLimits pupil_lim{-0.25f, 0.25f, -0.25f, 0.25f, 0.15f};
    cv::Point2f d[2];
    for (const Side s : kSides) {
        const cv::Point2f rp_new = to_rel(eye[s].fit.center);
        d[s] = (rp_new - rel0[idx(pupil_id(s))]) / iod0;
        const cv::Point2f st = (rp_new - rel[idx(pupil_id(s))]) / iod0;
        // The step is measured from the last accepted value; after a few held frames that value is
        // stale, and only the displacement from neutral is checked.
        const cv::Point2f st_used =
                eyes[s].pupil_held_run >= detail::kMaxHeldSteps ? cv::Point2f(0, 0) : st;
        if (eye[s].open && !plausible(d[s], st_used, pupil_lim)) {
            eye[s].held = true;
        }
    }
    // Head pitch and yaw move both pupils against the nose template by the same amount: when the
    // two eyes agree, a wider common displacement is head motion, not a wrong pupil.
    if (eye[0].open && eye[1].open && (eye[0].held || eye[1].held) && norm(d[0] - d[1]) < 0.06f) {
        const MotionLimits common_lim{-0.5f, 0.5f, -0.5f, 0.5f, 0.15f};
        for (const Side s : kSides) {
            const cv::Point2f st = (to_rel(eye[s].fit.center) - rel[idx(pupil_id(s))]) / iod0;
            eye[s].held = !plausible(d[s], st, common_lim);
        }
    }
    // Both eyes move together: if they moved apart by a lot, recompute the weaker one near the
    // position the stronger one implies (4.3.4: "if the eyes moved to the opposite direction").
    if (eye[0].open && eye[1].open && !eye[0].held && !eye[1].held && norm(d[0] - d[1]) > 0.1f) {
        const Side weak = eye[0].fit.ratio < eye[1].fit.ratio ? detail::kLeft : detail::kRight;
        const Side strong = weak == detail::kLeft ? detail::kRight : detail::kLeft;
        const cv::Point2f guess = from_rel(rel0[idx(pupil_id(weak))] + d[strong] * iod0);
        eye[weak].fit = find_pupil(g, guess, std::max(2, rp / 3), eyes[weak].pupil);
        eye[weak].open = eye[weak].fit.ratio > kOpenRatio;
    }
    for (const Side s : kSides) {
        if (eye[s].open && !eye[s].held) {
            pts[idx(pupil_id(s))] = eye[s].fit.center;
        } else if (eye[s].open) {
            pts[idx(pupil_id(s))] = pred(pupil_id(s));  // held: keep the last accepted offset
        }
    }
    // Roll and scale from the pupil line (the nose patch alone cannot see rotation well).
    if (pts[idx(P::LeftPupil)] && pts[idx(P::RightPupil)] && !eye[0].held && !eye[1].held) {
        const cv::Point2f v = *pts[idx(P::LeftPupil)] - *pts[idx(P::RightPupil)];
        const float th = std::atan2(v.y, v.x) - eye_angle0;
        const float sc = norm(v) / iod0;
        if (std::abs(th) < 0.5f && sc > 0.7f && sc < 1.4f) {
            theta = 0.5f * theta + 0.5f * th;
            scale = 0.8f * scale + 0.2f * sc;
        }
    }
    for (const Side s : kSides) {
        if (pts[idx(pupil_id(s))]) {
            rel[idx(pupil_id(s))] = to_rel(*pts[idx(pupil_id(s))]);
        }
        eyes[s].pupil_held_run = eye[s].held ? eyes[s].pupil_held_run + 1 : 0;
    }
    r.left_eye = eye[0].open ? EyeState::Open : EyeState::Closed;
    r.right_eye = eye[1].open ? EyeState::Open : EyeState::Closed;
    r.held_left_eye = eye[0].held;
    r.held_right_eye = eye[1].held;
    return eye;
}

void FaceTracker::Impl::measure_brow_and_lids(Side s, const EyeReading& eye, float iod,
                                              PointArray& pts, TrackResult& r) {
    const cv::Mat& g = work;
    const detail::EyeIds& id = detail::eye_ids(s);
    detail::EyeModel& model = eyes[s];
    const MotionLimits brow_lim{-0.15f, 0.15f, -0.2f, 0.3f, 0.12f};
    // The search column comes from the neutral offset alone: the measured centre follows the
    // ends and must not feed back into where the next frame searches.
    const cv::Point2f pm(from_rel(rel0[idx(id.brow_middle)]).x, pred0(id.brow_middle).y);
    const cv::Point2f eye_at = pts[idx(id.pupil)] ? *pts[idx(id.pupil)] : pred(id.pupil);
    const float pr = model.pupil.radius * scale;
    const BrowPrior bp{pred0(id.brow_inner).x, pred0(id.brow_outer).x, kBrowPrior * iod};
    const BrowFit bf = find_brow(
            g, pm.x, pm.y - 0.18f * iod, std::min(pm.y + 0.15f * iod, eye_at.y - 1.6f * pr),
            detail::inner_dir(s), kBrowReach * model.brow_len_inner * scale + 2,
            kBrowReach * model.brow_len_outer * scale + 2, kBrowEndFraction, &bp);
    // The brow centre moves with the ends (yaw shifts the whole brow); the vertical search
    // column only has to hit the brow. The data check looks at the centre as output.
    const float ends_x = 0.5f * (bf.inner.x + bf.outer.x) + model.brow_mid_off * scale;
    const cv::Point2f mid_out((1 - kBrowMidFromEnds) * bf.middle.x + kBrowMidFromEnds * ends_x,
                              bf.middle.y);
    bool ok = bf.valid;
    if (ok) {
        const cv::Point2f dm = (to_rel(mid_out) - rel0[idx(id.brow_middle)]) / iod0;
        const cv::Point2f st = model.brow_held_run >= detail::kMaxHeldSteps
                                       ? cv::Point2f(0, 0)
                                       : (to_rel(mid_out) - rel[idx(id.brow_middle)]) / iod0;
        ok = plausible(dm, st, brow_lim);
    }
    model.brow_held_run = ok ? 0 : model.brow_held_run + 1;
    const P brow_points[3] = {id.brow_middle, id.brow_inner, id.brow_outer};
    if (ok) {
        pts[idx(id.brow_middle)] = mid_out;
        pts[idx(id.brow_inner)] = bf.inner;
        pts[idx(id.brow_outer)] = bf.outer;
        for (P p : brow_points) {
            rel[idx(p)] = to_rel(*pts[idx(p)]);
        }
    } else {
        r.held_brows = true;
        for (P p : brow_points) {
            pts[idx(p)] = pred(p);
        }
    }
    const float brow_y = pts[idx(id.brow_middle)]->y;
    if (eye.open) {
        // Pupil energy near its open value: the upper lid lies in the upper half of the iris
        // band; a lowered brow or a weak pupil lets the search reach further down.
        const float low_reach = eye.fit.ratio > 0.8f ? 0.2f : 0.6f;
        const LidFit lf = find_eyelids(
                g, eye_at.x, std::max(brow_y + 0.08f * iod, eye_at.y - 2.2f * pr),
                eye_at.y + low_reach * pr - 0.4f * pr, eye_at.y + 0.3f * pr, eye_at.y + 2.0f * pr);
        const float lower0 = from_rel(rel0[idx(id.lower_lid)]).y;
        const float upper0 = from_rel(rel0[idx(id.upper_lid)]).y;
        const float upper_y = std::max(lf.upper_y, upper0 - kUpperLidRaise * pr);
        const float lower_y = std::max(upper_y, std::clamp(lf.lower_y, lower0 - kLowerLidRise * pr,
                                                           lower0 + kLowerLidDrop * pr));
        pts[idx(id.upper_lid)] = cv::Point2f(eye_at.x, upper_y);
        pts[idx(id.lower_lid)] = cv::Point2f(eye_at.x, lower_y);
    } else {
        const float y = find_lash_line(g, eye_at.x, eye_at.y - pr, eye_at.y + pr);
        pts[idx(id.upper_lid)] = cv::Point2f(eye_at.x, y);
        pts[idx(id.lower_lid)] = cv::Point2f(eye_at.x, y);
    }
    rel[idx(id.upper_lid)] = to_rel(*pts[idx(id.upper_lid)]);
    rel[idx(id.lower_lid)] = to_rel(*pts[idx(id.lower_lid)]);
}

}  // namespace tracker
