// SPDX-License-Identifier: MIT
// Head pose: a 3-D model of the neutral face (the init frame's points, given the depths of a
// generic head) and a robust perspective fit of its points rigid on the skull (the four eye
// corners, the nose base) to each frame's, giving yaw, pitch, roll and translation; and the
// inverse, a point's displacement in the face's own plane with the pose taken out (what the FAPs
// measure).
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <optional>

#include "tracker/face_tracker.hpp"

namespace tracker::detail {

/// Depth of a tracked point in front of the pupils (towards the camera), in units of the pupil
/// separation ES0: the MPEG-4 feature points of player_node's built-in head (scripts measure the
/// same head), a generic adult face.
[[nodiscard]] double model_depth_es(TrackedPoint p);

/// The same for an eye corner, and for the nose tip's patch.
[[nodiscard]] double model_depth_es(EyeCorner c);
[[nodiscard]] double nose_tip_depth_es();

/// The neutral face's own turn against the camera (rad, + to the subject's left as FAP 49), from
/// the nose's mirror axis against the eyes': the nose stands in front of the eyes, so a turned
/// face shows its nose beside the eyes' axis by its depth times the turn's sine. Both axes come
/// from the picture's symmetry, not from tracked points (placed from boxes, a few pixels off on a
/// blurred face). 0 when either band shows no symmetry. `gray` is the init frame, the points its
/// pixels.
[[nodiscard]] double measure_neutral_yaw(const cv::Mat& gray, cv::Point2f left_pupil,
                                         cv::Point2f right_pupil, cv::Point2f left_outer_corner,
                                         cv::Point2f right_outer_corner);

/// Degrees beyond which the far side of the face is foreshortened into the nose's shadow: its
/// eye, brow and lip corner are not followed (their FAPs unmasked).
inline constexpr double kMaxFollowYawDeg = 30.0;
/// Pitch beyond which the lids cover the pupils from the camera's view (eyeball FAPs unmasked).
inline constexpr double kMaxFollowPitchDeg = 25.0;

/// The neutral face as 3-D points in face axes (x the subject's left = image right, y up, z
/// towards the camera), in image pixels at the neutral face's depth, with the origin at the
/// neutral pupils' midpoint (the pivot). Built from the init frame's points: each point's image
/// position is back-projected to the generic depth, so the neutral pose reprojects it exactly.
class HeadModel {
public:
    HeadModel() = default;
    /// `neutral` holds image pixels (as FaceTracker::neutral()); needs both pupils. es0_px is the
    /// pupil separation, focal_px > 0 the assumed focal length, centre the principal point.
    /// neutral_yaw_rad is the neutral face's own turn against the camera (as FAP 49; see
    /// measure_neutral_yaw): each point's generic depth is laid along the face's normal, not the
    /// camera's axis. The neutral pose stays 0.
    HeadModel(const std::array<std::optional<cv::Point2f>, kNumTrackedPoints>& neutral,
              const EyeCornerArray& neutral_corners,
              const std::optional<cv::Point2f>& neutral_nose_tip, double es0_px, double focal_px,
              cv::Point2d centre, double neutral_yaw_rad = 0);

    [[nodiscard]] bool valid() const { return valid_; }
    [[nodiscard]] double focal() const { return f_; }
    [[nodiscard]] cv::Point2d centre() const { return c_; }
    [[nodiscard]] double es0() const { return es0_; }
    [[nodiscard]] double neutral_yaw_rad() const { return yaw0_; }
    [[nodiscard]] const std::optional<cv::Point3d>& point(TrackedPoint p) const {
        return m_[static_cast<std::size_t>(p)];
    }
    [[nodiscard]] const std::optional<cv::Point3d>& point(EyeCorner c) const {
        return corners_[static_cast<std::size_t>(c)];
    }
    [[nodiscard]] const std::optional<cv::Point3d>& nose_tip() const { return nose_tip_; }
    /// Image position of a face-axes model point under the pose (rotation about the pivot, then
    /// the pivot's translation).
    [[nodiscard]] cv::Point2d project(const HeadPose& pose, const cv::Point3d& m) const;
    /// The same with the pose's rotation matrix (pose_rotation) and translation given.
    [[nodiscard]] cv::Point2d project(const cv::Matx33d& rot, const cv::Point3d& t,
                                      const cv::Point3d& m) const;
    /// The displacement (dx, dy) in the face plane (face axes, neutral pixels) that takes point
    /// p's model position to image position `img` under the pose; nullopt without a model point.
    [[nodiscard]] std::optional<cv::Point2d> face_displacement(const HeadPose& pose, TrackedPoint p,
                                                               cv::Point2f img) const;
    /// The same for a model point.
    [[nodiscard]] std::optional<cv::Point2d> face_displacement(const HeadPose& pose,
                                                               const cv::Point3d& m,
                                                               cv::Point2f img) const;

private:
    bool valid_ = false;
    double f_ = 1;
    double es0_ = 1;
    double yaw0_ = 0;
    cv::Point2d c_;
    cv::Point3d pivot_cam_;  // the pivot in camera axes (x right, y down, z forward), neutral
    std::array<std::optional<cv::Point3d>, kNumTrackedPoints> m_{};
    std::array<std::optional<cv::Point3d>, kNumEyeCorners> corners_{};
    std::optional<cv::Point3d> nose_tip_;
};

/// Fits the head model's rigid points (eye corners, nose base) to one frame's (Gauss-Newton on
/// the reprojection error, Huber-weighted, and the worst point left out when the fit does not
/// explain them all, so one bad point cannot pull the head), and smooths the FAP angles over time
/// (a one-euro filter in frame units; the pose itself stays the frame's). Holds the last pose
/// when the frame gives too little to fit (fewer than three corners, no nose) or the fit explains
/// nothing.
class HeadPoseEstimator {
public:
    HeadPoseEstimator() = default;
    explicit HeadPoseEstimator(HeadModel model) : model_(std::move(model)) {}

    [[nodiscard]] const HeadModel& model() const { return model_; }
    /// The pose of this frame's points (state None while the model is invalid or r is Lost).
    HeadPose update(const TrackResult& r);
    /// The last pose given out (state None before the first or after reset()).
    [[nodiscard]] const HeadPose& last() const { return last_; }
    /// Forgets the history (after a Lost frame the head is found again anywhere).
    void reset();

    /// The raw fit of one frame from `start`, without smoothing or holding; nullopt when too few
    /// rigid points are defined. For tests and update().
    [[nodiscard]] std::optional<HeadPose> fit(const TrackResult& r, const HeadPose& start) const;
    /// Each eye's rotation in the head (TrackResult::gaze_rad) under `pose`.
    [[nodiscard]] std::array<std::optional<cv::Point2f>, 2> gaze(const TrackResult& r,
                                                                 const HeadPose& pose) const;

private:
    HeadModel model_;
    HeadPose last_;      // the last pose given out
    HeadPose last_raw_;  // the last raw fit (start of the next)
    bool have_ = false;
    std::array<double, 3> speed_{};  // smoothed per-frame change of each FAP angle
};

}  // namespace tracker::detail
