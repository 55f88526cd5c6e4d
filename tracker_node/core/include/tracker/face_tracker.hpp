// SPDX-License-Identifier: MIT
// FaceTracker: marker-free tracking of MPEG-4 feature points from gray video frames, and FAP
// output.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string_view>

#include "fap/fap_frame.hpp"
#include "fap/fapu.hpp"
#include "fap/feature_points.hpp"
#include "tracker/init_boxes.hpp"

namespace tracker {

/// Overall outcome of one frame.
enum class TrackState : std::uint8_t {
    Tracking,   ///< face found, every feature measured or checked
    EyeClosed,  ///< face found, at least one eye closed (its pupil is undefined)
    Held,       ///< face found, but the data check rejected some features; they hold old values
    Lost,       ///< no face: the nose not found near its last place, or the face region no longer
                ///< like the init face (a cut, a black frame, the face gone); FAPs are neutral
};
enum class EyeState : std::uint8_t { Open, Closed, Unknown };

/// Whether this frame's 3-D head pose was measured.
enum class HeadPoseState : std::uint8_t {
    None,      ///< no pose (Lost, or nothing measured yet): FAPs 48/49 unmasked
    Measured,  ///< fitted to this frame's rigid points
    Held,      ///< the last pose, kept: too few rigid points matched, or a fit that explains
               ///< nothing; the angles and the pose removal use the last pose
};

[[nodiscard]] std::string_view to_string(TrackState s);     ///< "tracking", "eye_closed", ...
[[nodiscard]] std::string_view to_string(EyeState s);       ///< "open", "closed", "unknown"
[[nodiscard]] std::string_view to_string(HeadPoseState s);  ///< "none", "measured", "held"

/// The MPEG-4 feature points the tracker measures, in this order (index = TrackedPoint value).
enum class TrackedPoint : std::uint8_t {
    LeftPupil,        ///< 3.5  (subject's left = image right)
    RightPupil,       ///< 3.6
    LeftUpperLid,     ///< 3.1  centre of the upper left eyelid
    RightUpperLid,    ///< 3.2
    LeftLowerLid,     ///< 3.3
    RightLowerLid,    ///< 3.4
    LeftBrowInner,    ///< 4.1
    RightBrowInner,   ///< 4.2
    LeftBrowMiddle,   ///< 4.3
    RightBrowMiddle,  ///< 4.4
    LeftBrowOuter,    ///< 4.5
    RightBrowOuter,   ///< 4.6
    UpperLipOuter,    ///< 8.1  middle of the outer upper lip contour
    LowerLipOuter,    ///< 8.2  middle of the outer lower lip contour
    LeftLipCorner,    ///< 8.3  left outer lip corner
    RightLipCorner,   ///< 8.4
    UpperLipInner,    ///< 2.2  middle of the inner upper lip contour
    LowerLipInner,    ///< 2.3  middle of the inner lower lip contour
    NoseBase,         ///< 9.15 bottom middle of the nose
    Chin,             ///< 2.1  chin (moves with the jaw; estimated from the lower lip and jaw edge)
};
inline constexpr int kNumTrackedPoints = 20;
/// The eye corners (canthi), rigid on the skull: what the head pose is fitted to and the gaze is
/// measured against. They drive no FAP. In this order (index = EyeCorner value).
enum class EyeCorner : std::uint8_t {
    LeftOuter,   ///< 3.7  the subject's left eye, outer corner (image right)
    LeftInner,   ///< 3.11
    RightInner,  ///< 3.8
    RightOuter,  ///< 3.12
};
inline constexpr int kNumEyeCorners = 4;
using EyeCornerArray = std::array<std::optional<cv::Point2f>, kNumEyeCorners>;
/// MPEG-4 id of an eye corner (EyeCorner::LeftOuter -> 3.7).
[[nodiscard]] fap::FeaturePointId feature_point_of(EyeCorner c);

/// MPEG-4 id of a tracked point (TrackedPoint::LeftPupil -> 3.5).
[[nodiscard]] fap::FeaturePointId feature_point_of(TrackedPoint p);
/// All tracked points in enum order, for loops (CSV columns, overlays).
[[nodiscard]] const std::array<TrackedPoint, kNumTrackedPoints>& tracked_points();

/// Rotation matrix of a pose in face axes: yaw about +y, then pitch about +x, then roll about +z
/// (R = Ry Rx Rz, the order player_node applies FAPs 49, 48, 50).
[[nodiscard]] cv::Matx33d pose_rotation(double yaw, double pitch, double roll);

/// 3-D head pose against the neutral (init) frame, from the points rigid on the skull (the eye
/// corners and the nose base) fitted to a 3-D model of the neutral face (the init frame's points
/// at a generic head's depths), with a perspective camera of an assumed focal length. The angles
/// have the signs of FAPs 48-50 (face axes: x the subject's left, y up, z towards the camera; the
/// rotation is yaw * pitch * roll), all 0 on the init frame.
struct HeadPose {
    HeadPoseState state = HeadPoseState::None;
    /// This frame's fit, what the other points are measured against.
    float yaw_rad = 0;    ///< FAP 49: + the head turns to the subject's left (nose to image right)
    float pitch_rad = 0;  ///< FAP 48: + the head tilts down
    float roll_rad = 0;   ///< FAP 50: + counter-clockwise on screen (as head_roll_rad)
    /// The same angles smoothed over time (a one-euro filter): what FAPs 48-50 carry.
    float smooth_yaw_rad = 0;
    float smooth_pitch_rad = 0;
    float smooth_roll_rad = 0;
    /// Translation of the neutral pupils' midpoint, face axes, in pixels at the neutral depth
    /// (z + = nearer the camera).
    cv::Point3f translation{0, 0, 0};
    float residual_px = 0;  ///< rms reprojection error of the rigid points (weighted)
    float focal_px = 0;     ///< the camera the pose is for: focal length and principal point
    cv::Point2f centre{0, 0};
    /// Turned beyond +-30 degrees of yaw, the far side (its lids, brow, lip corner) is not
    /// followed (those FAPs unmasked; its eyeball looks where the near one does from 15 degrees
    /// on); pitched beyond +-25 degrees, the lids cover the pupils (no gaze).
    bool left_hidden = false;
    bool right_hidden = false;
    bool eyes_covered = false;
};

/// Result of FaceTracker::track for one frame. Positions are image pixels (x right, y down) of the
/// frame passed in, sub-pixel. A point is nullopt when it is undefined this frame (closed eye's
/// pupil, or everything while Lost).
struct TrackResult {
    std::uint32_t frame_index = 0;  ///< 0 for the first track() call after construction
    TrackState state = TrackState::Lost;
    EyeState left_eye = EyeState::Unknown;   ///< subject's left
    EyeState right_eye = EyeState::Unknown;  ///< subject's right
    float confidence = 0;                    ///< 0..1: overall belief in this frame's measurements
    std::array<std::optional<cv::Point2f>, kNumTrackedPoints> points{};
    /// Head motion against the first frame, in the image plane: translation of the nose (image
    /// pixels), in-plane rotation (radians; positive = counter-clockwise on screen, the head tilts
    /// to the subject's right, the sign of FAP 50 head_roll) and scale (1 = same size as neutral).
    cv::Point2f head_translation{0, 0};
    float head_roll_rad = 0;
    float head_scale = 1;
    /// Mouth shape chosen from the database (section 4.2): "closed", "open", "open_teeth", ...
    std::string_view mouth_shape = "unknown";
    /// Feature groups whose new measurement the data check (4.3.4) rejected this frame.
    bool held_mouth = false;
    bool held_left_eye = false;
    bool held_right_eye = false;
    bool held_brows = false;
    /// The eye corners and the nose tip (9.3) the head pose is fitted to (nullopt: not matched
    /// this frame, or Lost).
    EyeCornerArray eye_corners{};
    std::optional<cv::Point2f> nose_tip;
    /// 3-D head pose (FAPs 48-50); every FAP but those is measured in the head's frame with it.
    HeadPose head_pose;
    /// Each eye's rotation in the head against the neutral, radians with the signs of FAPs 23-26
    /// (x = yaw, + to the subject's left; y = pitch, + down): the pupil against its own eye's
    /// corners, the pose taken out. nullopt for a closed eye, an unmatched corner or no pose.
    /// [0] the subject's left eye.
    std::array<std::optional<cv::Point2f>, 2> gaze_rad{};

    [[nodiscard]] const std::optional<cv::Point2f>& point(TrackedPoint p) const {
        return points[static_cast<std::size_t>(p)];
    }
    std::optional<cv::Point2f>& point(TrackedPoint p) {
        return points[static_cast<std::size_t>(p)];
    }
};

/// Tuning knobs. The defaults are tuned on franck.webm frames 0-2499 (see docs/tracker.md).
struct TrackerOptions {
    float search_scale = 1.0f;     ///< multiplies every search window (bigger = slower, robuster)
    int lost_frames_to_reset = 3;  ///< frames of failed nose match before state becomes Lost
    float min_nose_score = 0.45f;  ///< normalised correlation below which the nose match fails
    bool head_pose = true;         ///< estimate the 3-D head pose (TrackResult::head_pose)
    /// Focal length (px) assumed for the head pose; 0: the frame's width (a webcam's ~53 degree
    /// horizontal field of view). The angles depend on it only weakly.
    float focal_px = 0;
    /// The neutral face's own turn from the camera, degrees (+ to the subject's left, as FAP 49),
    /// which shapes the 3-D face model the pose is fitted to; nullopt: measured from the first
    /// frame's symmetry (FaceTracker::neutral_yaw_deg). 0, the paper's frontal neutral, by default:
    /// on franck the measured turn helps the pose against the annotation's reference and hurts it
    /// against dlib's and the avatar's transfer (docs/eval.md).
    std::optional<float> neutral_yaw_deg = 0.0f;
};

/// Marker-free face feature tracker after Goto et al. (MiraLab): nose template for global motion,
/// edge energies for mouth, pupils, brows and lids, a data check, and a per-frame state.
///
///   auto boxes = tracker::auto_init(first_gray).value();    // or load_init_boxes("init.json")
///   tracker::FaceTracker t(boxes, first_gray);
///   for (each frame gray) {
///       auto r = t.track(gray);
///       fap::FapFrame f = tracker::to_faps(r, t.neutral_points(), t.fapu());
///   }
class FaceTracker {
public:
    /// Learns the neutral face from `first_gray` (CV_8UC1) and the boxes on it. Throws InputError
    /// if the image is empty or not CV_8UC1, or a box is empty/outside the image or implausible.
    FaceTracker(const InitBoxes& boxes, const cv::Mat& first_gray,
                const TrackerOptions& options = {});
    ~FaceTracker();
    FaceTracker(FaceTracker&&) noexcept;
    FaceTracker& operator=(FaceTracker&&) noexcept;
    FaceTracker(const FaceTracker&) = delete;
    FaceTracker& operator=(const FaceTracker&) = delete;

    /// Tracks one CV_8UC1 frame of the same size as the first one (no allocation after warm-up).
    /// Never throws for image content; throws InputError for a wrong type or size.
    [[nodiscard]] TrackResult track(const cv::Mat& gray);

    /// FAP units measured on the neutral (first) frame, in pixels, from neutral_points().
    [[nodiscard]] const fap::Fapu& fapu() const;
    /// Neutral positions of the tracked points, in image pixels of the first frame with z = 0
    /// (Vec3.x = pixel x, Vec3.y = pixel y: IMAGE axes, not face axes). They are what track()
    /// measures on the first frame, so tracking that frame gives FAPs of 0.
    [[nodiscard]] fap::FeaturePointSet neutral_points() const;
    /// How far (px, the largest over the points) the tracking stages placed a point on the first
    /// frame from where the init searches put it; the neutral was moved by that much. A few px is
    /// normal; much more means the init boxes are off.
    [[nodiscard]] float neutral_rebase_px() const;
    /// The neutral face's own turn against the camera the head model assumes, degrees (+ to the
    /// subject's left, as FAP 49): TrackerOptions::neutral_yaw_deg, or measured from the face's
    /// symmetry on the first frame. The head pose is measured from the neutral (0 there).
    [[nodiscard]] double neutral_yaw_deg() const;
    /// The same neutral positions as a TrackResult (state Tracking), for overlays.
    [[nodiscard]] const TrackResult& neutral() const;
    /// Boxes the tracker was built from (after split_mouth_box when sub-regions were missing).
    [[nodiscard]] const InitBoxes& boxes() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Converts one TrackResult to MPEG-4 FAPs (section 4.4): each point's displacement from its
/// neutral position in the face's own plane, with the head pose taken out, in FAPU:
/// value = d / X0 * 1024. With a head pose (result.head_pose not None) the displacement is the
/// one that, on the neutral face model turned by the pose, lands on the tracked point (a yawed
/// mouth is not a wider mouth, a head turn is not a glance); without one, head translation, roll
/// and scale are removed in the image plane. Image y down -> face +y up; image x right -> face +x
/// (a non-mirrored camera shows the subject's left on the image right, and MPEG-4 +x is the
/// subject's left). Emits open_jaw (3), inner lip 4, 5, 8..13 (from 2.2/2.3 and the corners),
/// outer lip 51..60, eyelids 19..22, eyeball yaw/pitch 23..26 (the pupil against the head),
/// eyebrows 31..38, and head pitch 48, yaw 49 (unmasked without a pose) and roll 50. Values are
/// clamped to each FAP's legal range (fap_info(n).min_value()..max_abs_value()). Undefined points
/// leave their FAPs unmasked, and so do the far side's eye, brow and lip corner beyond 30 degrees
/// of yaw (and the eyeballs beyond 25 of pitch); a Lost frame gives all the above FAPs masked with
/// value 0 (neutral). `neutral` is in image pixels as returned by FaceTracker::neutral_points().
/// With the neutral's eye corners (FaceTracker::neutral().eye_corners), the brows are measured
/// against their eye's corners instead, where both frames have them.
[[nodiscard]] fap::FapFrame to_faps(const TrackResult& result, const fap::FeaturePointSet& neutral,
                                    const fap::Fapu& fapu,
                                    const EyeCornerArray& neutral_corners = {});

}  // namespace tracker
