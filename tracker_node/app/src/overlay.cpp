// SPDX-License-Identifier: MIT
// Overlay drawing.
#include "overlay.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "fap/error.hpp"

namespace tracker::app {
namespace {

using P = TrackedPoint;
const cv::Scalar kBox{200, 200, 200};
const cv::Scalar kPupil{0, 255, 255};
const cv::Scalar kBrow{255, 160, 0};
const cv::Scalar kLid{0, 255, 0};
const cv::Scalar kLip{0, 0, 255};
const cv::Scalar kNose{255, 0, 255};
const cv::Scalar kHeld{0, 140, 255};

cv::Point px(const cv::Point2f& p) { return {cvRound(p.x), cvRound(p.y)}; }

// The init boxes move with the head: translated with the nose, rotated by the roll and scaled
// about it, so the overlay shows where the tracker believes the regions are now.
void draw_box(cv::Mat& img, const cv::Rect& r, const cv::Point2f& pivot, const TrackResult& t) {
    if (r.area() <= 0) {
        return;
    }
    const float c = std::cos(t.head_roll_rad);
    const float s = std::sin(t.head_roll_rad);
    const cv::Point2f d = (cv::Point2f(static_cast<float>(r.x) + static_cast<float>(r.width) / 2,
                                       static_cast<float>(r.y) + static_cast<float>(r.height) / 2) -
                           pivot) *
                          t.head_scale;
    // Counter-clockwise on screen (y down): x' = x c + y s, y' = -x s + y c.
    const cv::Point2f centre =
            pivot + t.head_translation + cv::Point2f(d.x * c + d.y * s, -d.x * s + d.y * c);
    const cv::RotatedRect box(
            centre,
            cv::Size2f(static_cast<float>(r.width), static_cast<float>(r.height)) * t.head_scale,
            -t.head_roll_rad * 180.0f / static_cast<float>(CV_PI));
    std::array<cv::Point2f, 4> corners;
    box.points(corners.data());
    std::vector<cv::Point> poly;
    for (const auto& p : corners) {
        poly.push_back(px(p));
    }
    cv::polylines(img, poly, true, kBox, 1, cv::LINE_AA);
}

void polyline(cv::Mat& img, const TrackResult& r, std::initializer_list<P> pts,
              const cv::Scalar& color, bool closed) {
    std::vector<cv::Point> v;
    for (const P p : pts) {
        if (const auto& pt = r.point(p)) {
            v.push_back(px(*pt));
        }
    }
    if (v.size() >= 2) {
        cv::polylines(img, v, closed && v.size() > 2, color, 1, cv::LINE_AA);
    }
}

void dots(cv::Mat& img, const TrackResult& r, std::initializer_list<P> pts, const cv::Scalar& c) {
    for (const P p : pts) {
        if (const auto& pt = r.point(p)) {
            cv::circle(img, px(*pt), 2, c, cv::FILLED, cv::LINE_AA);
        }
    }
}

// A lid line spans the eye's width (taken from the pupil box) through the lid's centre point.
void lid_line(cv::Mat& img, const std::optional<cv::Point2f>& lid, float half_width,
              const cv::Scalar& c) {
    if (lid) {
        cv::line(img, px({lid->x - half_width, lid->y}), px({lid->x + half_width, lid->y}), c, 1,
                 cv::LINE_AA);
    }
}

void pupil(cv::Mat& img, const std::optional<cv::Point2f>& p,
           const std::optional<cv::Point2f>& upper, const std::optional<cv::Point2f>& lower,
           EyeState eye, float radius, const cv::Scalar& c) {
    if (p && eye != EyeState::Closed) {
        cv::circle(img, px(*p), std::max(2, cvRound(radius)), c, 1, cv::LINE_AA);
        cv::drawMarker(img, px(*p), c, cv::MARKER_CROSS, 5, 1);
    } else if (upper && lower) {
        // Closed eye: a bar where the lids meet.
        const cv::Point2f mid = (*upper + *lower) * 0.5f;
        cv::line(img, px({mid.x - radius, mid.y}), px({mid.x + radius, mid.y}), c, 2);
    }
}

// The head's axes from the nose base, half an IOD long (orthographic): x the subject's left in
// red, y up in green, z towards the camera in blue; orange while the pose is held.
void head_axes(cv::Mat& img, const TrackResult& r) {
    const HeadPose& hp = r.head_pose;
    const auto& nb = r.point(P::NoseBase);
    const auto& lp = r.point(P::LeftPupil);
    const auto& rp = r.point(P::RightPupil);
    if (hp.state == HeadPoseState::None || !nb) {
        return;
    }
    const float len = 0.5f * (lp && rp ? std::hypot(lp->x - rp->x, lp->y - rp->y) : 30.0f);
    const cv::Matx33d rot =
            pose_rotation(hp.smooth_yaw_rad, hp.smooth_pitch_rad, hp.smooth_roll_rad);
    const bool held = hp.state == HeadPoseState::Held;
    const std::array<cv::Scalar, 3> colours = {cv::Scalar{0, 0, 255}, cv::Scalar{0, 220, 0},
                                               cv::Scalar{255, 80, 0}};
    for (int a = 0; a < 3; ++a) {
        const cv::Point2f tip(*nb + len * cv::Point2f(static_cast<float>(rot(0, a)),
                                                      -static_cast<float>(rot(1, a))));
        cv::arrowedLine(img, px(*nb), px(tip), held ? kHeld : colours[static_cast<std::size_t>(a)],
                        1, cv::LINE_AA, 0, 0.15);
    }
}

}  // namespace

void draw_overlay(cv::Mat& bgr, const TrackResult& r, const InitBoxes& boxes, std::uint32_t frame) {
    const cv::Point2f pivot(
            static_cast<float>(boxes.nose.x) + static_cast<float>(boxes.nose.width) / 2,
            static_cast<float>(boxes.nose.y) + static_cast<float>(boxes.nose.height) / 2);
    for (const cv::Rect& b : {boxes.left_pupil, boxes.right_pupil, boxes.left_brow,
                              boxes.right_brow, boxes.nose, boxes.mouth}) {
        draw_box(bgr, b, pivot, r);
    }
    const float eye_half =
            1.6f * static_cast<float>(std::max(boxes.left_pupil.width, boxes.right_pupil.width));
    const float iris_r =
            0.35f * static_cast<float>(std::max(boxes.left_pupil.width, boxes.right_pupil.width));
    const cv::Scalar left_eye_c = r.held_left_eye ? kHeld : kLid;
    const cv::Scalar right_eye_c = r.held_right_eye ? kHeld : kLid;
    lid_line(bgr, r.point(P::LeftUpperLid), eye_half * 0.5f, left_eye_c);
    lid_line(bgr, r.point(P::LeftLowerLid), eye_half * 0.5f, left_eye_c);
    lid_line(bgr, r.point(P::RightUpperLid), eye_half * 0.5f, right_eye_c);
    lid_line(bgr, r.point(P::RightLowerLid), eye_half * 0.5f, right_eye_c);
    pupil(bgr, r.point(P::LeftPupil), r.point(P::LeftUpperLid), r.point(P::LeftLowerLid),
          r.left_eye, iris_r, r.held_left_eye ? kHeld : kPupil);
    pupil(bgr, r.point(P::RightPupil), r.point(P::RightUpperLid), r.point(P::RightLowerLid),
          r.right_eye, iris_r, r.held_right_eye ? kHeld : kPupil);

    const cv::Scalar brow_c = r.held_brows ? kHeld : kBrow;
    polyline(bgr, r, {P::LeftBrowInner, P::LeftBrowMiddle, P::LeftBrowOuter}, brow_c, false);
    polyline(bgr, r, {P::RightBrowInner, P::RightBrowMiddle, P::RightBrowOuter}, brow_c, false);
    dots(bgr, r,
         {P::LeftBrowInner, P::LeftBrowMiddle, P::LeftBrowOuter, P::RightBrowInner,
          P::RightBrowMiddle, P::RightBrowOuter},
         brow_c);

    const cv::Scalar lip_c = r.held_mouth ? kHeld : kLip;
    polyline(bgr, r, {P::LeftLipCorner, P::UpperLipOuter, P::RightLipCorner, P::LowerLipOuter},
             lip_c, true);
    polyline(bgr, r, {P::LeftLipCorner, P::UpperLipInner, P::RightLipCorner, P::LowerLipInner},
             lip_c, true);
    dots(bgr, r,
         {P::UpperLipOuter, P::LowerLipOuter, P::LeftLipCorner, P::RightLipCorner, P::UpperLipInner,
          P::LowerLipInner},
         lip_c);
    dots(bgr, r, {P::NoseBase, P::Chin}, kNose);
    // The rigid points the head pose is fitted to: the eye corners and the nose tip.
    for (const auto& c : r.eye_corners) {
        if (c) {
            cv::drawMarker(bgr, px(*c), kNose, cv::MARKER_TILTED_CROSS, 5, 1);
        }
    }
    if (r.nose_tip) {
        cv::drawMarker(bgr, px(*r.nose_tip), kNose, cv::MARKER_TILTED_CROSS, 5, 1);
    }
    head_axes(bgr, r);

    char pose_text[64] = "";
    if (r.head_pose.state != HeadPoseState::None) {
        constexpr double kDeg = 180.0 / CV_PI;
        std::snprintf(pose_text, sizeof pose_text, " ypr %.0f/%.0f/%.0f%s",
                      r.head_pose.smooth_yaw_rad * kDeg, r.head_pose.smooth_pitch_rad * kDeg,
                      r.head_pose.smooth_roll_rad * kDeg,
                      r.head_pose.state == HeadPoseState::Held ? " pose held" : "");
    }
    char text[200];
    std::snprintf(
            text, sizeof text, "#%u %s %.2f mouth:%s%s%s%s", frame,
            std::string(to_string(r.state)).c_str(), static_cast<double>(r.confidence),
            std::string(r.mouth_shape).c_str(),
            (r.held_mouth || r.held_brows || r.held_left_eye || r.held_right_eye) ? " held" : "",
            pose_text, r.state == TrackState::Lost ? " LOST" : "");
    const double scale = std::max(0.35, bgr.cols / 900.0);
    const cv::Point org(4, 4 + cvRound(22 * scale));
    cv::putText(bgr, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, {0, 0, 0}, 3, cv::LINE_AA);
    cv::putText(bgr, text, org, cv::FONT_HERSHEY_SIMPLEX, scale,
                r.state == TrackState::Lost ? cv::Scalar{0, 0, 255} : cv::Scalar{255, 255, 255}, 1,
                cv::LINE_AA);
}

}  // namespace tracker::app
