// SPDX-License-Identifier: MIT
// Head pose (tracker_node/core/src/head/head_pose.*): the fit recovers known poses of a synthetic
// head from its eye corners and nose, the neutral is exactly 0, one bad corner cannot pull the
// head, neither a glance nor a blink moves or holds it, a frame with too little is held, the gaze
// is the eye's rotation in the head, and to_faps takes the pose out of the other points (a yawed
// mouth is not a wider mouth).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <tuple>

#include "head/head_pose.hpp"
#include "tracker/face_tracker.hpp"

namespace {

using tracker::EyeCorner;
using tracker::HeadPose;
using tracker::HeadPoseState;
using tracker::TrackedPoint;
using tracker::TrackResult;
using tracker::TrackState;
using tracker::detail::HeadModel;
using tracker::detail::HeadPoseEstimator;
using P = TrackedPoint;
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kEs = 55.0;  // pupil separation, px
constexpr double kFocal = 400.0;
const cv::Point2d kCentre(180, 144);

// A frontal neutral face at 360x288, IOD 55 px, in image pixels.
TrackResult neutral_face() {
    TrackResult r;
    r.state = TrackState::Tracking;
    const auto set = [&](P p, double x, double y) {
        r.point(p) =
                cv::Point2f(static_cast<float>(170 + x * kEs), static_cast<float>(120 - y * kEs));
    };
    set(P::LeftPupil, 0.5, 0);
    set(P::RightPupil, -0.5, 0);
    set(P::LeftUpperLid, 0.5, 0.1);
    set(P::RightUpperLid, -0.5, 0.1);
    set(P::LeftLowerLid, 0.5, -0.1);
    set(P::RightLowerLid, -0.5, -0.1);
    set(P::LeftBrowInner, 0.18, 0.29);
    set(P::RightBrowInner, -0.18, 0.29);
    set(P::LeftBrowMiddle, 0.49, 0.47);
    set(P::RightBrowMiddle, -0.49, 0.47);
    set(P::LeftBrowOuter, 0.91, 0.30);
    set(P::RightBrowOuter, -0.91, 0.30);
    set(P::UpperLipOuter, 0, -0.94);
    set(P::LowerLipOuter, 0, -1.22);
    set(P::LeftLipCorner, 0.44, -1.06);
    set(P::RightLipCorner, -0.44, -1.06);
    set(P::UpperLipInner, 0, -1.08);
    set(P::LowerLipInner, 0, -1.08);
    set(P::NoseBase, 0, -0.73);
    set(P::Chin, 0, -1.73);
    const auto at = [](double x, double y) {
        return cv::Point2f(static_cast<float>(170 + x * kEs), static_cast<float>(120 - y * kEs));
    };
    r.eye_corners = {at(0.71, 0), at(0.29, 0), at(-0.29, 0), at(-0.71, 0)};
    r.nose_tip = at(0, -0.58);
    return r;
}

// The tracked points of `n` as to_faps's neutral.
fap::FeaturePointSet points_of(const TrackResult& n) {
    fap::FeaturePointSet s;
    for (const P q : tracker::tracked_points()) {
        s.set(tracker::feature_point_of(q), fap::Vec3{n.point(q)->x, n.point(q)->y, 0});
    }
    return s;
}

HeadModel model_of(const TrackResult& n) {
    return HeadModel(n.points, n.eye_corners, n.nose_tip, kEs, kFocal, kCentre);
}

cv::Point2f to_2f(cv::Point2d p) { return {static_cast<float>(p.x), static_cast<float>(p.y)}; }

HeadPose pose(double yaw_deg, double pitch_deg, double roll_deg, cv::Point3f t = {0, 0, 0}) {
    HeadPose p;
    p.state = HeadPoseState::Measured;
    p.yaw_rad = static_cast<float>(yaw_deg * kDeg);
    p.pitch_rad = static_cast<float>(pitch_deg * kDeg);
    p.roll_rad = static_cast<float>(roll_deg * kDeg);
    p.smooth_yaw_rad = p.yaw_rad;
    p.smooth_pitch_rad = p.pitch_rad;
    p.smooth_roll_rad = p.roll_rad;
    p.translation = t;
    return p;
}

// Every point of the model seen under a pose.
TrackResult seen(const HeadModel& m, const HeadPose& p) {
    TrackResult r;
    r.state = TrackState::Tracking;
    for (const P q : tracker::tracked_points()) {
        if (const auto& mp = m.point(q)) {
            r.point(q) = to_2f(m.project(p, *mp));
        }
    }
    for (std::size_t c = 0; c < r.eye_corners.size(); ++c) {
        if (const auto& mp = m.point(static_cast<EyeCorner>(c))) {
            r.eye_corners[c] = to_2f(m.project(p, *mp));
        }
    }
    if (m.nose_tip()) {
        r.nose_tip = to_2f(m.project(p, *m.nose_tip()));
    }
    return r;
}

// The left pupil turned in its eyeball (radius 0.19 ES0) by yaw / pitch, seen under the pose.
void glance(const HeadModel& m, const HeadPose& p, double yaw_deg, double pitch_deg,
            TrackResult& r) {
    const double radius = 0.19 * kEs;
    const cv::Point3d moved =
            *m.point(P::LeftPupil) +
            cv::Point3d(radius * std::tan(yaw_deg * kDeg), -radius * std::tan(pitch_deg * kDeg), 0);
    r.point(P::LeftPupil) = to_2f(m.project(p, moved));
}

TEST(HeadPose, NeutralReprojectsExactlyAndFitsToZero) {
    const TrackResult n = neutral_face();
    const HeadModel m = model_of(n);
    ASSERT_TRUE(m.valid());
    for (const P q : tracker::tracked_points()) {
        const cv::Point2d img = m.project(HeadPose{}, *m.point(q));
        EXPECT_NEAR(img.x, n.point(q)->x, 1e-3);
        EXPECT_NEAR(img.y, n.point(q)->y, 1e-3);
    }
    const HeadPoseEstimator e(m);
    const auto fit = e.fit(n, HeadPose{});
    ASSERT_TRUE(fit);
    EXPECT_NEAR(fit->yaw_rad, 0, 1e-6);
    EXPECT_NEAR(fit->pitch_rad, 0, 1e-6);
    EXPECT_NEAR(fit->roll_rad, 0, 1e-6);
}

TEST(HeadPose, RecoversKnownPoses) {
    const HeadModel m = model_of(neutral_face());
    const HeadPoseEstimator e(m);
    for (const auto& [y, p, r] : {std::array{20.0, 0.0, 0.0}, std::array{-30.0, 10.0, 5.0},
                                  std::array{10.0, -20.0, -8.0}, std::array{0.0, 20.0, 0.0}}) {
        const HeadPose truth = pose(y, p, r, {4, -3, 10});
        // From rest, the pull towards the last pose costs a little of a sudden turn (< 2.5 deg;
        // it grows as the rigid points' depths shrink: 2.1 deg at -30 since the nose base sits
        // at 0.24 ES0, under 2 at 0.35)...
        auto fit = e.fit(seen(m, truth), HeadPose{});
        ASSERT_TRUE(fit);
        EXPECT_NEAR(fit->yaw_rad / kDeg, y, 2.5);
        // ... and a head that stays there is fitted exactly within a few frames.
        for (int frame = 0; frame < 12; ++frame) {
            fit = e.fit(seen(m, truth), *fit);
            ASSERT_TRUE(fit);
        }
        EXPECT_NEAR(fit->yaw_rad / kDeg, y, 0.05) << y << " " << p << " " << r;
        EXPECT_NEAR(fit->pitch_rad / kDeg, p, 0.05) << y << " " << p << " " << r;
        EXPECT_NEAR(fit->roll_rad / kDeg, r, 0.05) << y << " " << p << " " << r;
        EXPECT_NEAR(fit->translation.z, 10, 0.5);
    }
}

// The Ry Rx Rz angles (degrees) of a face-axes rotation, as pose_rotation builds it.
std::array<double, 3> angles_deg(const cv::Matx33d& m) {
    return {std::atan2(m(0, 2), m(2, 2)) / kDeg, std::asin(-m(1, 2)) / kDeg,
            std::atan2(m(1, 0), m(1, 1)) / kDeg};
}

TEST(HeadPose, ATurnedNeutralIsModelledAlongTheFacesNormal) {
    // A person whose neutral frame is turned -10 degrees and rolled 8 from the camera (franck's
    // is), then turns about the head's own vertical axis. The pose is the rotation since the
    // neutral in camera axes; a model that lays the generic depths along the face's normal
    // recovers it, one that lays them along the camera's axis is sheared and reads pitch.
    const HeadModel truth = model_of(neutral_face());
    const cv::Matx33d r0 = tracker::pose_rotation(-10 * kDeg, 0, 8 * kDeg);
    const auto seen_at = [&](const cv::Matx33d& r) {
        const auto a = angles_deg(r);
        return seen(truth, pose(a[0], a[1], a[2]));
    };
    const TrackResult neutral = seen_at(r0);
    const HeadModel square(neutral.points, neutral.eye_corners, neutral.nose_tip, kEs, kFocal,
                           kCentre);
    const HeadModel turned(neutral.points, neutral.eye_corners, neutral.nose_tip, kEs, kFocal,
                           kCentre, -10 * kDeg);
    EXPECT_NEAR(turned.neutral_yaw_rad(), -10 * kDeg, 1e-12);
    double worst_square = 0;
    for (const double turn : {-10.0, 10.0, 20.0}) {
        const cv::Matx33d rel = r0 * tracker::pose_rotation(turn * kDeg, 0, 0) * r0.t();
        const auto expected = angles_deg(rel);
        const TrackResult frame = seen_at(rel * r0);
        for (const HeadModel* m : {&turned, &square}) {
            const HeadPoseEstimator e(*m);
            auto fit = e.fit(frame, HeadPose{});
            for (int k = 0; fit && k < 12; ++k) {
                fit = e.fit(frame, *fit);
            }
            ASSERT_TRUE(fit);
            const double pitch_error = fit->pitch_rad / kDeg - expected[1];
            if (m == &turned) {
                EXPECT_NEAR(fit->yaw_rad / kDeg, expected[0], 0.05) << turn;
                EXPECT_NEAR(pitch_error, 0, 0.05) << turn;
                EXPECT_NEAR(fit->roll_rad / kDeg, expected[2], 0.05) << turn;
            } else {
                worst_square = std::max(worst_square, std::abs(pitch_error));
            }
        }
    }
    EXPECT_GT(worst_square, 0.5);
}

TEST(HeadPose, OneBadCornerCannotPullTheHead) {
    const HeadModel m = model_of(neutral_face());
    const HeadPoseEstimator e(m);
    const HeadPose truth = pose(15, 5, 0);
    TrackResult r = seen(m, truth);
    *r.eye_corners[0] += cv::Point2f(3, -9);  // a hand, or a squint's fold taken for the corner
    auto fit = e.fit(r, truth);
    ASSERT_TRUE(fit);
    EXPECT_NEAR(fit->yaw_rad / kDeg, 15, 0.5);
    EXPECT_NEAR(fit->pitch_rad / kDeg, 5, 0.5);
    EXPECT_NEAR(fit->roll_rad / kDeg, 0, 0.5);
}

TEST(HeadPose, AGlanceOrABlinkNeitherMovesNorHoldsTheHead) {
    HeadPoseEstimator e(model_of(neutral_face()));
    const HeadModel& m = e.model();
    const HeadPose truth = pose(12, -6, 3);
    for (int i = 0; i < 15; ++i) {
        ASSERT_EQ(e.update(seen(m, truth)).state, HeadPoseState::Measured);
    }
    TrackResult r = seen(m, truth);
    glance(m, truth, 20, 12, r);     // the eye turns, the head does not
    r.point(P::RightPupil).reset();  // and the other eye blinks
    const HeadPose p = e.update(r);
    EXPECT_EQ(p.state, HeadPoseState::Measured);
    // The pupils weigh a tenth of a rigid point (they steady the roll): a 20 degree glance moves
    // the head by a tenth of a degree, not by the glance.
    EXPECT_NEAR(p.yaw_rad / kDeg, 12, 0.3);
    EXPECT_NEAR(p.pitch_rad / kDeg, -6, 0.3);
    EXPECT_NEAR(p.roll_rad / kDeg, 3, 0.3);
}

TEST(HeadPose, HoldsWithoutTheNoseOrTwoCornersAndForgetsWhenLost) {
    HeadPoseEstimator e(model_of(neutral_face()));
    const HeadModel& m = e.model();
    const HeadPose first = e.update(seen(m, pose(12, 0, 0)));
    EXPECT_EQ(first.state, HeadPoseState::Measured);
    TrackResult no_nose = seen(m, pose(12, 0, 0));
    no_nose.point(P::NoseBase).reset();
    const HeadPose held = e.update(no_nose);
    EXPECT_EQ(held.state, HeadPoseState::Held);
    EXPECT_FLOAT_EQ(held.yaw_rad, first.yaw_rad);
    TrackResult two_corners = seen(m, pose(12, 0, 0));
    two_corners.eye_corners[0].reset();
    two_corners.eye_corners[1].reset();
    two_corners.nose_tip.reset();
    EXPECT_EQ(e.update(two_corners).state, HeadPoseState::Held);
    TrackResult lost;
    lost.state = TrackState::Lost;
    EXPECT_EQ(e.update(lost).state, HeadPoseState::None);
    EXPECT_EQ(e.update(no_nose).state, HeadPoseState::None);  // nothing to hold after Lost
}

TEST(HeadPose, GazeIsTheEyesRotationInTheHead) {
    HeadPoseEstimator e(model_of(neutral_face()));
    const HeadModel& m = e.model();
    for (const auto& [head, yaw, pitch] :
         {std::tuple{pose(0, 0, 0), 15.0, 0.0}, std::tuple{pose(-12, 8, 4), 15.0, -10.0},
          std::tuple{pose(10, -5, 0), -12.0, 8.0}}) {
        TrackResult r = seen(m, head);
        glance(m, head, yaw, pitch, r);
        const auto g = e.gaze(r, head);
        ASSERT_TRUE(g[0]);
        EXPECT_NEAR(g[0]->x / kDeg, yaw, 0.2);
        EXPECT_NEAR(g[0]->y / kDeg, pitch, 0.2);
        ASSERT_TRUE(g[1]);  // the other eye looks ahead
        EXPECT_NEAR(g[1]->x / kDeg, 0, 0.2);
        EXPECT_NEAR(g[1]->y / kDeg, 0, 0.2);
        // A pose 3 degrees off moves the corners with the pupil: the gaze barely changes (what is
        // left is the iris lying behind the corners' mean depth).
        HeadPose off = head;
        off.yaw_rad += static_cast<float>(3 * kDeg);
        const auto g_off = e.gaze(r, off);
        ASSERT_TRUE(g_off[0]);
        EXPECT_NEAR(g_off[0]->x / kDeg, yaw, 1.5);
    }
    // Turned away beyond 15 degrees, the far eye looks where the near one does.
    {
        const HeadPose away = pose(20, 0, 0);  // to the subject's left: the left eye is the far one
        TrackResult r = seen(m, away);
        glance(m, away, 30, 0, r);  // the far pupil seems to slide (foreshortened)
        const auto g = e.gaze(r, away);
        ASSERT_TRUE(g[0] && g[1]);
        EXPECT_NEAR(g[0]->x, g[1]->x, 1e-6);
        EXPECT_NEAR(g[0]->x / kDeg, 0, 0.2);
    }
    // A closed eye or a held pupil gives no gaze, the open one still does.
    TrackResult r = seen(m, HeadPose{});
    r.point(P::RightPupil).reset();
    r.held_left_eye = true;
    const auto g = e.gaze(r, pose(0, 0, 0));
    EXPECT_FALSE(g[0]);
    EXPECT_FALSE(g[1]);
    r.held_left_eye = false;
    EXPECT_TRUE(e.gaze(r, pose(0, 0, 0))[0]);
}

TEST(HeadPose, FarSideIsHiddenBeyondThirtyDegrees) {
    HeadPoseEstimator e(model_of(neutral_face()));
    HeadPose p;
    for (int i = 0; i < 60; ++i) {  // the smoothing settles
        p = e.update(seen(e.model(), pose(38, 0, 0)));
    }
    EXPECT_NEAR(p.yaw_rad / kDeg, 38, 0.05);
    EXPECT_NEAR(p.smooth_yaw_rad / kDeg, 38, 0.5);
    EXPECT_TRUE(p.left_hidden);  // turned to its left: the left side faces away
    EXPECT_FALSE(p.right_hidden);
}

TEST(HeadPose, FaceDisplacementTakesThePoseOut) {
    const HeadModel m = model_of(neutral_face());
    const HeadPose p = pose(-25, 15, 6, {3, 2, -20});
    // The left lip corner moved 4 px sideways and 2 px up in the face plane.
    const cv::Point3d moved = *m.point(P::LeftLipCorner) + cv::Point3d(4, 2, 0);
    const cv::Point2d img = m.project(p, moved);
    const auto d = m.face_displacement(
            p, P::LeftLipCorner, cv::Point2f(static_cast<float>(img.x), static_cast<float>(img.y)));
    ASSERT_TRUE(d);
    EXPECT_NEAR(d->x, 4, 0.05);
    EXPECT_NEAR(d->y, 2, 0.05);
}

TEST(HeadPose, ToFapsMeasuresTheBrowsAgainstTheirEyeCorners) {
    const TrackResult n = neutral_face();
    const fap::FeaturePointSet neutral = points_of(n);
    const fap::Fapu fapu = fap::Fapu::from_neutral(neutral);
    const auto measured = [&](TrackResult r) {
        r.head_pose = pose(0, 0, 0);
        r.head_pose.focal_px = static_cast<float>(kFocal);
        r.head_pose.centre = cv::Point2f(kCentre);
        return r;
    };
    const std::vector<P> eye_points = {P::LeftPupil,       P::RightPupil,     P::LeftUpperLid,
                                       P::RightUpperLid,   P::LeftLowerLid,   P::RightLowerLid,
                                       P::LeftBrowInner,   P::RightBrowInner, P::LeftBrowMiddle,
                                       P::RightBrowMiddle, P::LeftBrowOuter,  P::RightBrowOuter};
    // The eyes, brows and all, 4 px lower than the pose says (a nod it read short): no brow moved
    // on the skull. Against the whole-face pose the brows read 4 px down.
    TrackResult shifted = n;
    for (const P q : eye_points) {
        shifted.point(q)->y += 4;
    }
    for (auto& c : shifted.eye_corners) {
        c->y += 4;
    }
    const fap::FapFrame f = tracker::to_faps(measured(shifted), neutral, fapu, n.eye_corners);
    for (const int k : {31, 32, 33, 34, 35, 36}) {
        ASSERT_TRUE(f.has(k)) << k;
        EXPECT_LE(std::abs(f.value(k)), 3) << "FAP " << k;
    }
    const fap::FapFrame against_pose = tracker::to_faps(measured(shifted), neutral, fapu);
    EXPECT_LT(against_pose.value(33), -60);  // what it was before the eyes' own frame
    // Raised 3 px over still eyes, the brows move by 3 px in ENS; the upper lid closing 2 px, in
    // IRISD.
    TrackResult raised = n;
    for (const P q : {P::LeftBrowInner, P::RightBrowInner, P::LeftBrowMiddle, P::RightBrowMiddle,
                      P::LeftBrowOuter, P::RightBrowOuter}) {
        raised.point(q)->y -= 3;
    }
    raised.point(P::LeftUpperLid)->y += 2;
    const fap::FapFrame g = tracker::to_faps(measured(raised), neutral, fapu, n.eye_corners);
    for (const int k : {31, 32, 33, 34, 35, 36}) {
        EXPECT_NEAR(g.value(k), 3 / fapu.ens0 * 1024, 3) << "FAP " << k;
    }
    EXPECT_NEAR(g.value(19), 2 / fapu.irisd0 * 1024, 3);
    EXPECT_LE(std::abs(g.value(20)), 3);
    // The inner corners' patches slid 3 px down (the nose's side over them as the head turns):
    // the brows are measured from the outer corners and move by what the eyes' line tilts, under
    // half the 1.5 px the corners' midpoints moved (from the midpoints, as before: that 1.5 px).
    TrackResult inner_slid = n;
    for (const EyeCorner c : {EyeCorner::LeftInner, EyeCorner::RightInner}) {
        inner_slid.eye_corners[static_cast<std::size_t>(c)]->y += 3;
    }
    const fap::FapFrame h = tracker::to_faps(measured(inner_slid), neutral, fapu, n.eye_corners);
    for (const int k : {31, 32, 33, 34, 35, 36}) {
        ASSERT_TRUE(h.has(k)) << k;
        EXPECT_LE(std::abs(h.value(k)), 0.5 * 1.5 / fapu.ens0 * 1024) << "FAP " << k;
    }
}

TEST(HeadPose, ToFapsGivesPoseFapsAndAStillMouthUnderYaw) {
    const TrackResult n = neutral_face();
    const fap::FeaturePointSet neutral = points_of(n);
    const fap::Fapu fapu = fap::Fapu::from_neutral(neutral);
    const HeadModel m(n.points, n.eye_corners, n.nose_tip, fapu.es0, kFocal, kCentre);
    TrackResult r = seen(m, pose(20, -10, 5));
    r.head_pose = pose(20, -10, 5);
    r.head_pose.focal_px = static_cast<float>(kFocal);
    r.head_pose.centre = cv::Point2f(kCentre);
    r.gaze_rad = {cv::Point2f(0, 0), cv::Point2f(0, 0)};
    const fap::FapFrame f = tracker::to_faps(r, neutral, fapu);
    EXPECT_NEAR(f.value(49), 20 * kDeg * 1e5, 2);
    EXPECT_NEAR(f.value(48), -10 * kDeg * 1e5, 2);
    EXPECT_NEAR(f.value(50), 5 * kDeg * 1e5, 2);
    for (const int k : {3, 4, 5, 6, 7, 23, 24, 25, 26, 31, 32, 51, 52, 53, 54}) {
        EXPECT_TRUE(f.has(k)) << k;
        EXPECT_LE(std::abs(f.value(k)), 3) << "FAP " << k;
    }
    // Turned past 30 degrees: the far side's FAPs are not sent, the near side's are.
    r = seen(m, pose(-36, 0, 0));
    r.head_pose = pose(-36, 0, 0);
    r.head_pose.right_hidden = true;
    r.head_pose.focal_px = static_cast<float>(kFocal);
    r.head_pose.centre = cv::Point2f(kCentre);
    r.gaze_rad = HeadPoseEstimator(m).gaze(r, r.head_pose);
    const fap::FapFrame g = tracker::to_faps(r, neutral, fapu);
    EXPECT_EQ(g.value(24), g.value(23));  // the far eyeball looks where the near one does
    EXPECT_FALSE(g.has(54));              // right outer lip corner
    EXPECT_FALSE(g.has(32));              // right inner brow
    EXPECT_TRUE(g.has(23));
    EXPECT_TRUE(g.has(53));
    EXPECT_TRUE(g.has(49));
}

}  // namespace
