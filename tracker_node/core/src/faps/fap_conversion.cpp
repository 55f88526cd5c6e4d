// SPDX-License-Identifier: MIT
// to_faps (4.4): neutral-relative displacements of the tracked points in FAPU, head motion removed.
#include <algorithm>
#include <cmath>

#include "head/head_pose.hpp"
#include "tracker/face_tracker.hpp"

namespace tracker {
namespace {

using P = TrackedPoint;

struct Disp {
    double x = 0, y = 0;  // face axes: +x subject's left (image right), +y up; neutral pixels
};

// A FAP driven by the displacement of one tracked point or the mean of two (the midpoints 2.6,
// 8.5, ... between a lip middle and a corner are not tracked; their motion is interpolated).
struct FapSource {
    int fap;
    P a;
    std::optional<P> b;
};

constexpr std::array<FapSource, 40> kSources = {{
        {3, P::Chin, {}},
        {4, P::UpperLipInner, {}},
        {5, P::LowerLipInner, {}},
        {6, P::LeftLipCorner, {}},
        {7, P::RightLipCorner, {}},
        {8, P::UpperLipInner, P::LeftLipCorner},
        {9, P::UpperLipInner, P::RightLipCorner},
        {10, P::LowerLipInner, P::LeftLipCorner},
        {11, P::LowerLipInner, P::RightLipCorner},
        {12, P::LeftLipCorner, {}},
        {13, P::RightLipCorner, {}},
        {19, P::LeftUpperLid, {}},
        {20, P::RightUpperLid, {}},
        {21, P::LeftLowerLid, {}},
        {22, P::RightLowerLid, {}},
        {31, P::LeftBrowInner, {}},
        {32, P::RightBrowInner, {}},
        {33, P::LeftBrowMiddle, {}},
        {34, P::RightBrowMiddle, {}},
        {35, P::LeftBrowOuter, {}},
        {36, P::RightBrowOuter, {}},
        {37, P::LeftBrowInner, {}},
        {38, P::RightBrowInner, {}},
        {51, P::UpperLipOuter, {}},
        {52, P::LowerLipOuter, {}},
        {53, P::LeftLipCorner, {}},
        {54, P::RightLipCorner, {}},
        {55, P::UpperLipOuter, P::LeftLipCorner},
        {56, P::UpperLipOuter, P::RightLipCorner},
        {57, P::LowerLipOuter, P::LeftLipCorner},
        {58, P::LowerLipOuter, P::RightLipCorner},
        {59, P::LeftLipCorner, {}},
        {60, P::RightLipCorner, {}},
        // Eyeballs are rotations, handled below; listed for the Lost case.
        {23, P::LeftPupil, {}},
        {24, P::RightPupil, {}},
        {25, P::LeftPupil, {}},
        {26, P::RightPupil, {}},
        {48, P::NoseBase, {}},
        {49, P::NoseBase, {}},
        {50, P::NoseBase, {}},
}};

// Each eye's corners, image-left first: the left eye (image right) inner then outer.
constexpr std::array<std::array<EyeCorner, 2>, 2> kEyeCornerPairs = {
        {{EyeCorner::LeftInner, EyeCorner::LeftOuter},
         {EyeCorner::RightOuter, EyeCorner::RightInner}}};

// An eye's frame in the image: its outer corner, the unit vector from it to the other eye (image
// right) and the face's size there against the neutral's. The outer corner, not the corners'
// midpoint: its patch (the skin beyond it) is the steadier of the two, where the nose's side
// slides over the inner one's as the head turns (against franck's annotation 0.8-1.8 px median
// against 1.4-3.2); the brows' FAPs against the annotated brows r 0.54 -> 0.67 (31) and
// 0.74 -> 0.78 (32) on 0-2499.
struct EyeFrame {
    cv::Point2d origin;
    cv::Point2d along;
    double span = 0;  // the length the size is measured on
};

std::optional<EyeFrame> eye_frame(const EyeCornerArray& corners, int eye) {
    const auto mid = [&](int e) -> std::optional<cv::Point2d> {
        const auto& a = corners[static_cast<std::size_t>(kEyeCornerPairs[e][0])];
        const auto& b = corners[static_cast<std::size_t>(kEyeCornerPairs[e][1])];
        if (!a || !b) {
            return std::nullopt;
        }
        return 0.5 * (cv::Point2d(*a) + cv::Point2d(*b));
    };
    const auto& outer_corner =
            corners[static_cast<std::size_t>(kEyeCornerPairs[eye][eye == 0 ? 1 : 0])];
    if (!mid(eye) || !outer_corner) {
        return std::nullopt;
    }
    const cv::Point2d outer(*outer_corner);
    // The line from it to the other eye is the longer, steadier baseline; the eye's own corners
    // else.
    cv::Point2d line;
    if (const auto other = mid(1 - eye)) {
        line = eye == 0 ? outer - *other : *other - outer;
    } else {
        line = cv::Point2d(*corners[static_cast<std::size_t>(kEyeCornerPairs[eye][1])]) -
               cv::Point2d(*corners[static_cast<std::size_t>(kEyeCornerPairs[eye][0])]);
    }
    const double span = std::hypot(line.x, line.y);
    if (!(span > 1e-6)) {
        return std::nullopt;
    }
    return EyeFrame{outer, line / span, span};
}

// The subject's side a point is on: -1 right, +1 left, 0 the midline.
int side_of(P p) {
    switch (p) {
        case P::LeftPupil:
        case P::LeftUpperLid:
        case P::LeftLowerLid:
        case P::LeftBrowInner:
        case P::LeftBrowMiddle:
        case P::LeftBrowOuter:
        case P::LeftLipCorner:
            return 1;
        case P::RightPupil:
        case P::RightUpperLid:
        case P::RightLowerLid:
        case P::RightBrowInner:
        case P::RightBrowMiddle:
        case P::RightBrowOuter:
        case P::RightLipCorner:
            return -1;
        default:
            return 0;
    }
}

// The eye a brow point (MPEG-4 group 4) is measured against: 0 the subject's left, 1 the right,
// -1 none.
int eye_of(P p) {
    if (feature_point_of(p).group != 4) {
        return -1;
    }
    return side_of(p) > 0 ? 0 : 1;
}

std::int32_t clamp_value(int fap, double v) {
    const fap::FapInfo& info = fap::fap_info(fap);
    const double lo = info.min_value();
    const double hi = info.max_abs_value();
    return static_cast<std::int32_t>(std::lround(std::clamp(v, lo, hi)));
}

}  // namespace

fap::FapFrame to_faps(const TrackResult& r, const fap::FeaturePointSet& neutral,
                      const fap::Fapu& fapu, const EyeCornerArray& neutral_corners) {
    fap::FapFrame f;
    f.frame_number = r.frame_index;
    if (r.state == TrackState::Lost) {
        // Hold the neutral face: every FAP the tracker drives is sent as 0.
        for (const FapSource& s : kSources) {
            f.set(s.fap, 0);
        }
        return f;
    }
    const auto neutral_of = [&](P p) -> std::optional<cv::Point2d> {
        const auto v = neutral.get(feature_point_of(p));
        if (!v) {
            return std::nullopt;
        }
        return cv::Point2d(v->x, v->y);
    };
    const HeadPose& pose = r.head_pose;
    const bool have_pose = pose.state != HeadPoseState::None;
    // The far side of a face turned beyond 30 degrees is not followed.
    const auto hidden = [&](P p) {
        const int side = side_of(p);
        return (side > 0 && pose.left_hidden) || (side < 0 && pose.right_hidden);
    };
    detail::HeadModel model;
    if (have_pose) {
        std::array<std::optional<cv::Point2f>, kNumTrackedPoints> n{};
        for (const P p : tracked_points()) {
            if (const auto v = neutral_of(p)) {
                n[static_cast<std::size_t>(p)] = cv::Point2f(*v);
            }
        }
        model = detail::HeadModel(n, {}, {}, fapu.es0, pose.focal_px, cv::Point2d(pose.centre));
    }
    // Without a pose, undo the head's image-plane motion: p_neutral_frame = A0 + R(-roll_img)
    // (p - A) / scale, with A the nose base now and A0 the neutral one. roll_img is
    // clockwise-positive (image axes).
    const auto nb0 = neutral_of(P::NoseBase);
    const auto& nb = r.point(P::NoseBase);
    const double roll_img = -static_cast<double>(r.head_roll_rad);
    const double c = std::cos(-roll_img);
    const double s = std::sin(-roll_img);
    const double scale = r.head_scale > 0.1f ? static_cast<double>(r.head_scale) : 1.0;
    const auto disp_2d = [&](P p) -> std::optional<Disp> {
        const auto& cur = r.point(p);
        const auto n0 = neutral_of(p);
        if (!cur || !n0 || !nb0 || !nb) {
            return std::nullopt;
        }
        // The nose base moves rigidly with the head, so it anchors the head frame.
        const cv::Point2d a(nb->x, nb->y);
        const cv::Point2d v(cur->x - a.x, cur->y - a.y);
        const cv::Point2d q(nb0->x + (c * v.x - s * v.y) / scale,
                            nb0->y + (s * v.x + c * v.y) / scale);
        // Non-mirrored camera: image x right is towards the subject's LEFT, face +x (the viewer's
        // right); image y down is face -y.
        return Disp{q.x - n0->x, -(q.y - n0->y)};
    };
    // With a pose: the displacement in the face plane that, on the turned model, lands on the
    // tracked point (face axes already).
    const auto disp_3d = [&](P p) -> std::optional<Disp> {
        const auto& cur = r.point(p);
        if (!cur) {
            return std::nullopt;
        }
        const auto d = model.face_displacement(pose, p, *cur);
        if (!d) {
            return std::nullopt;
        }
        return Disp{d->x, d->y};
    };
    // A brow against its eye's corners, which are rigid on the skull: a pose fitted to the whole
    // face leaves errors of several pixels there (a nod it read short stretched the face, and
    // the brows' FAPs followed the nod instead of the brows). The lids stay with the pose: against
    // the corners they matched the annotation better but the person's eye openness worse.
    const auto disp_eye = [&](P p) -> std::optional<Disp> {
        const int e = eye_of(p);
        const auto& cur = r.point(p);
        const auto n0 = neutral_of(p);
        if (e < 0 || !cur || !n0) {
            return std::nullopt;
        }
        const auto now = eye_frame(r.eye_corners, e);
        const auto then = eye_frame(neutral_corners, e);
        if (!now || !then) {
            return std::nullopt;
        }
        const double size = now->span / then->span;
        // Turned, the eyes' line is foreshortened; the face's height is not.
        const double turn = have_pose ? std::max(0.5, std::cos(double(pose.yaw_rad))) : 1.0;
        const auto local = [](const EyeFrame& fr, cv::Point2d q) {
            const cv::Point2d d = q - fr.origin;
            // Image y is down: "up" is the along vector turned a quarter clockwise on screen.
            return cv::Point2d(d.dot(fr.along), d.x * fr.along.y - d.y * fr.along.x);
        };
        const cv::Point2d q = local(*now, cv::Point2d(*cur));
        const cv::Point2d q0 = local(*then, *n0);
        return Disp{q.x / size - q0.x, q.y * turn / size - q0.y};
    };
    const auto disp = [&](P p) -> std::optional<Disp> {
        if (hidden(p)) {
            return std::nullopt;
        }
        if (eye_of(p) >= 0) {
            if (const auto d = disp_eye(p)) {
                return d;
            }
        }
        if (!have_pose) {
            return disp_2d(p);
        }
        if (p == P::Chin) {
            // The chin is not measured: the tracker places it at its neutral place in the
            // image-plane head frame, lowered by the inner-lip gap's growth. That growth, with the
            // pose out, is what it stands for.
            const auto up = disp_3d(P::UpperLipInner);
            const auto lo = disp_3d(P::LowerLipInner);
            if (!up || !lo || !r.point(P::Chin)) {
                return std::nullopt;
            }
            return Disp{0, lo->y - up->y};
        }
        return disp_3d(p);
    };
    const auto project = [&](int fap, const Disp& d) {
        const fap::FapInfo& info = fap::fap_info(fap);
        const double dx = info.direction.x;
        const double dy = info.direction.y;
        const double n = std::hypot(dx, dy);
        if (n < 1e-9) {
            return 0.0;
        }
        return (d.x * dx + d.y * dy) / n;
    };
    for (const FapSource& src : kSources) {
        const fap::FapInfo& info = fap::fap_info(src.fap);
        if (info.unit == fap::FapuKind::AU || info.unit == fap::FapuKind::None) {
            continue;
        }
        auto da = disp(src.a);
        if (!da) {
            continue;
        }
        Disp d = *da;
        if (src.b) {
            const auto db = disp(*src.b);
            if (!db) {
                continue;
            }
            d = {0.5 * (d.x + db->x), 0.5 * (d.y + db->y)};
        }
        f.set(src.fap, clamp_value(src.fap, to_fap_value(project(src.fap, d), info.unit, fapu)));
    }
    // Eyeballs: the tracker's rotation of each eye in the head (against its corners).
    const std::array<std::pair<int, int>, 2> eye_faps = {{{23, 25}, {24, 26}}};
    for (std::size_t e = 0; e < eye_faps.size(); ++e) {
        if (const auto& g = r.gaze_rad[e]) {
            const auto [yaw_fap, pitch_fap] = eye_faps[e];
            f.set(yaw_fap, clamp_value(yaw_fap, to_fap_value(g->x, fap::FapuKind::AU, fapu)));
            f.set(pitch_fap, clamp_value(pitch_fap, to_fap_value(g->y, fap::FapuKind::AU, fapu)));
        }
    }
    if (have_pose) {
        f.set(48, clamp_value(48, to_fap_value(pose.smooth_pitch_rad, fap::FapuKind::AU, fapu)));
        f.set(49, clamp_value(49, to_fap_value(pose.smooth_yaw_rad, fap::FapuKind::AU, fapu)));
        f.set(50, clamp_value(50, to_fap_value(pose.smooth_roll_rad, fap::FapuKind::AU, fapu)));
    } else {
        f.set(50, clamp_value(50, to_fap_value(r.head_roll_rad, fap::FapuKind::AU, fapu)));
    }
    return f;
}

}  // namespace tracker
