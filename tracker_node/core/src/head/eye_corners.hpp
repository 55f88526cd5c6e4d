// SPDX-License-Identifier: MIT
// The eye corners (canthi) and the nose tip as texture patches of the neutral frame: points rigid
// on the skull that neither a glance, a blink nor a smile moves, for the head pose and the gaze.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <optional>

#include "head/neutral_patch.hpp"
#include "tracker/face_tracker.hpp"

namespace tracker::detail {

/// One frame's rigid points (work pixels; nullopt: not matched).
struct RigidPoints {
    EyeCornerArray corners{};
    std::optional<cv::Point2f> nose_tip;
};

/// The four corner patches and the nose tip's, learned on the neutral work image and matched in
/// each frame against those same neutral patches (no drift), near where the last frame's moved
/// with the nose.
class RigidPatches {
public:
    RigidPatches() = default;
    /// Places each corner where a generic eye puts it from the pupils (0.21 of the pupil
    /// separation towards the nose and away from it), moved onto the strongest corner texture
    /// nearby, and the nose tip's patch above the nose base. Work pixels.
    RigidPatches(const cv::Mat& work, cv::Point2f left_pupil, cv::Point2f right_pupil,
                 cv::Point2f nose_base);

    /// Matches each patch within `radius` of where it is predicted: its last place moved by
    /// `shift` (the nose's motion since the last frame), pulled towards its neutral place moved
    /// by `from_neutral` (the nose's motion since the neutral frame); a weak match is undefined.
    /// `scale` is the face's size against the neutral (a person leaning back) and `roll` its
    /// image rotation (radians, clockwise on screen positive): the patches are matched at that
    /// size and angle.
    RigidPoints track(const cv::Mat& work, cv::Point2f shift, cv::Point2f from_neutral, int radius,
                      float scale = 1.0f, float roll = 0.0f);
    /// Where the head's pose puts each point this frame (work pixels; nullopt: no say): the next
    /// frame's search starts there, so a patch that slid off its corner cannot wander on.
    void follow(const std::array<std::optional<cv::Point2f>, kNumEyeCorners + 1>& posed);
    /// Forgets the motion (after the face was lost and found again at `shift` from the neutral).
    void reset(cv::Point2f shift);

private:
    static constexpr std::size_t kTip = kNumEyeCorners;  // the nose tip's index
    static constexpr std::size_t kCount = kNumEyeCorners + 1;
    bool valid_ = false;
    std::array<NeutralPatch, kCount> patch_;
    std::array<cv::Point2f, kCount> neutral_{};  // the points, work px
    std::array<cv::Point2f, kCount> last_{};
    std::array<std::optional<cv::Point2f>, kCount> matched_{};  // last frame's matches
    cv::Mat score_;
};

}  // namespace tracker::detail
