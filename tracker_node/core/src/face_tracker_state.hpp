// SPDX-License-Identifier: MIT
// FaceTracker's private state, split by feature: the eyes (pupil, brow, lids) per side, the mouth
// (profile model, corners per side) and the head frame the nose anchors. face_tracker.cpp runs
// the frame; track_eyes.cpp and track_mouth.cpp learn and measure their features.
#pragma once

#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "face_signature.hpp"
#include "head/eye_corners.hpp"
#include "head/head_pose.hpp"
#include "intensity_normalizer.hpp"
#include "tracker/face_tracker.hpp"
#include "tracker/stages.hpp"

namespace tracker::detail {

using P = TrackedPoint;
constexpr std::size_t idx(P p) { return static_cast<std::size_t>(p); }
using PointArray = std::array<std::optional<cv::Point2f>, kNumTrackedPoints>;

// Held frames after which a pupil's or brow's step check is dropped (its last accepted value is
// stale).
constexpr int kMaxHeldSteps = 5;

inline cv::Point2f center(const cv::Rect& r) {
    return {static_cast<float>(r.x) + 0.5f * static_cast<float>(r.width - 1),
            static_cast<float>(r.y) + 0.5f * static_cast<float>(r.height - 1)};
}
inline cv::Point2f rotate(cv::Point2f v, float a) {
    const float c = std::cos(a);
    const float s = std::sin(a);
    return {c * v.x - s * v.y, s * v.x + c * v.y};
}
inline float norm(cv::Point2f v) { return std::hypot(v.x, v.y); }

/// One side of the face: 0 = the subject's left (image right), 1 = the subject's right.
enum Side : int { kLeft = 0, kRight = 1 };
inline constexpr std::array<Side, 2> kSides{kLeft, kRight};

/// The points of one eye region, by side.
struct EyeIds {
    P pupil, brow_inner, brow_middle, brow_outer, upper_lid, lower_lid;
};
inline const EyeIds& eye_ids(Side s) {
    static const EyeIds kIds[2] = {{P::LeftPupil, P::LeftBrowInner, P::LeftBrowMiddle,
                                    P::LeftBrowOuter, P::LeftUpperLid, P::LeftLowerLid},
                                   {P::RightPupil, P::RightBrowInner, P::RightBrowMiddle,
                                    P::RightBrowOuter, P::RightUpperLid, P::RightLowerLid}};
    return kIds[s];
}
inline P corner_id(Side s) { return s == kLeft ? P::LeftLipCorner : P::RightLipCorner; }
/// Image x direction from the eye towards the nose: the subject's left brow's inner end is on
/// the image left.
inline int inner_dir(Side s) { return s == kLeft ? -1 : 1; }

/// What init learns of one eye region, and its running data-check state.
struct EyeModel {
    PupilModel pupil;
    float brow_len_inner = 0;  // neutral brow half-lengths from its centre (work px)
    float brow_len_outer = 0;
    float brow_mid_off = 0;  // neutral brow centre x minus the mid-point of its ends
    int pupil_held_run = 0;  // consecutive frames the pupil was held
    int brow_held_run = 0;   // and the brow
};

/// One eye's measurement this frame, shared by the pupil, brow and lid steps.
struct EyeReading {
    PupilFit fit;
    bool open = false;
    bool held = false;
};

/// What init learns of one lip corner.
struct CornerModel {
    cv::Mat templ;          // texture around the neutral corner (fallback search)
    cv::Point2f templ_off;  // corner relative to the template's top-left
    float line_depth = 4;   // depth of the lip line just inside the neutral corner
};

}  // namespace tracker::detail

namespace tracker {

struct FaceTracker::Impl {
    using P = detail::P;
    using PointArray = detail::PointArray;
    using Side = detail::Side;

    InitBoxes boxes;
    TrackerOptions opt;
    cv::Size frame_size;
    float k = 1;     // image pixels per work pixel
    cv::Mat scaled;  // the frame at work scale, as it came
    cv::Mat work;    // the same with the face's gray levels normalised: what the stages read
    detail::IntensityNormalizer intensity;
    float denoise_sigma = 0;  // Gaussian blur of the work image on a noisy video (0: none)
    cv::Rect2f face_box0;     // the face region (brows to chin) relative to the anchor, neutral
    detail::FaceSignature signature;  // that region on the init frame: is the face still there?

    // Neutral face, work coordinates.
    cv::Mat nose_templ;
    cv::Point2f nose_tl0;
    cv::Point2f anchor_off;  // anchor (nose centre) relative to the template's top-left
    float iod0 = 1;
    float eye_angle0 = 0;
    std::array<detail::EyeModel, 2> eyes;
    MouthModel mouth_model;
    LipProfiles lips;                // the closed lips' own profiles: they measure the opening
    float closed_gap = 0;            // the closed mouth's inner-lip gap, neutral scale (work px)
    float closed_above = 0;          // of which above the lip line
    float closed_open = 0;           // the lips' profiles' own opening on the init frame
    float lower_lip0 = 0;            // the neutral lower lip's thickness, neutral scale (work px)
    bool measuring_neutral = false;  // rebase(): track() on the init frame
    bool relearn_lips = false;  // the init's lip line was faint: learn the lips again when clear
    float mouth_y0_off = 0;     // profile start relative to the nose base, head frame
    int mouth_len = 0;
    std::array<detail::CornerModel, 2> corners;
    detail::RigidPatches rigid;  // eye corners, nose tip: the head pose's and the gaze's anchors
    std::array<cv::Point2f, kNumTrackedPoints> rel0{};  // neutral offsets from the anchor
    TrackResult neutral_result;
    float rebase_shift = 0;  // largest init-vs-track disagreement on the first frame (px)
    fap::Fapu fapu;
    detail::HeadPoseEstimator head_pose;  // the neutral's 3-D model and the per-frame pose fit

    // Running state: the head frame (nose anchor, rotation, scale) and each point's offset in it.
    cv::Point2f nose_tl;
    cv::Point2f nose_vel{0, 0};
    float theta = 0;  // image-axes rotation (clockwise on screen positive)
    float scale = 1;
    std::array<cv::Point2f, kNumTrackedPoints> rel{};
    MouthFit last_mouth;
    bool have_mouth = false;
    int fail_count = 0;  // consecutive frames the nose was not found or the face not there
    bool lost = false;
    std::uint32_t frame = 0;
    cv::Mat score_buf;
    std::vector<float> profile;

    cv::Point2f anchor() const { return nose_tl + anchor_off; }
    cv::Point2f to_rel(cv::Point2f p) const { return detail::rotate(p - anchor(), -theta) / scale; }
    cv::Point2f from_rel(cv::Point2f r) const {
        return anchor() + detail::rotate(r * scale, theta);
    }
    /// Where a point is predicted this frame: its last accepted offset in the head frame.
    cv::Point2f pred(P p) const { return from_rel(rel[detail::idx(p)]); }
    /// A prediction that leans 70 % on the neutral offset, so a wrong measurement cannot drag
    /// the search away for good (no drift).
    cv::Point2f pred0(P p) const {
        return from_rel(0.7f * rel0[detail::idx(p)] + 0.3f * rel[detail::idx(p)]);
    }
    cv::Point2f out(cv::Point2f w) const {  // work -> image pixel (pixel-centre convention)
        return {(w.x + 0.5f) * k - 0.5f, (w.y + 0.5f) * k - 0.5f};
    }
    cv::Point2f in(cv::Point2f img) const {  // image -> work pixel, out()'s inverse
        return {(img.x + 0.5f) / k - 0.5f, (img.y + 0.5f) / k - 0.5f};
    }
    cv::Rect to_work(const cv::Rect& r) const;
    /// The face region in the head frame as it is now (work pixels).
    detail::FaceSignature::Placement face_placement() const;
    /// Its bounding box.
    cv::Rect face_box() const { return face_placement().bounds; }
    /// The face region if the nose template's top-left were at `nose_top_left`, level and at
    /// the neutral scale (re-acquisition).
    detail::FaceSignature::Placement face_placement_at(cv::Point2f nose_top_left) const;
    /// Lost: looks for the person's face in the whole frame; true if it was found (the head
    /// frame is reset there).
    bool reacquire();
    /// work = the frame at work scale with its gray levels normalised; `smoothing` is the share
    /// of this frame in the face's intensity statistics (0 keeps the mapping as it is).
    void make_work(const cv::Mat& gray, float smoothing);

    // Init (face_tracker.cpp orchestrates; each feature learns in its own file).
    void learn(const cv::Mat& gray);
    void learn_eye(Side s, cv::Point2f pupil, PointArray& pts);  // brow and lids
    cv::Point2f learn_nose_base(const cv::Rect& nose, PointArray& pts);
    void learn_mouth(PointArray& pts);
    void rebase(const cv::Mat& gray);

    // Per frame.
    TrackResult step(const cv::Mat& gray);
    void measure(TrackResult& r);
    std::array<detail::EyeReading, 2> measure_pupils(PointArray& pts, TrackResult& r);
    void measure_brow_and_lids(Side s, const detail::EyeReading& eye, float iod, PointArray& pts,
                               TrackResult& r);
    float measure_mouth(float iod, PointArray& pts, TrackResult& r);  // the corners' score 0..1
    TrackResult lost_result();
    TrackResult to_output(const PointArray& pts, TrackResult r) const;
    /// The rigid patches' next searches start where this frame's pose puts them.
    void follow_pose(const HeadPose& pose);
};

}  // namespace tracker
