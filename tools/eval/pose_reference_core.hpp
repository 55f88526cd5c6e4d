// SPDX-License-Identifier: MIT
// A head-pose reference from the FG-NET 68-point annotation of franck: PnP of the rigid annotated
// points against a published mean 3-D face, frame 0 as the zero pose, the angles in the signs of
// FAPs 48-50. And the figures of a tracker's head pose against it (r, mean error, bias, the
// longest held stretch) and the reference's own frame-to-frame noise.
#pragma once

#include <cmath>
#include <cstddef>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace fap::eval {

/// Head angles in degrees, in the signs of the FAPs: yaw (FAP 49) + the head turns to the
/// subject's left (the nose to image right), pitch (FAP 48) + the head tilts down, roll (FAP 50)
/// + counter-clockwise on screen (the subject's left eye rises). The rotation is
/// yaw * pitch * roll about the face axes (x the subject's left, y up, z towards the camera), as
/// tracker::HeadPose composes it.
struct Angles {
    double yaw = 0;
    double pitch = 0;
    double roll = 0;
};

/// One annotated frame: 68 points in image pixels (pixel-index convention).
using Landmarks = std::vector<cv::Point2d>;

/// Reads franck_gt68_webm360.txt (or dlib_points' output): '#' comment lines, then one line per
/// frame, `frame x0 y0 ... x67 y67`, frames numbered 0, 1, 2, ... in order. Throws fap::InputError
/// naming the file (and line) when it cannot be read, a line is short, has a non-number or an
/// out-of-order frame number, or there is no frame.
[[nodiscard]] std::vector<Landmarks> read_fgnet_68(const std::filesystem::path& path);

/// One rigid point: its FG-NET index, its iBUG-68 counterpart and that point of the mean face
/// (model units, about millimetres; x image right, y down, z away from the camera).
struct RigidPoint {
    int fgnet = 0;
    int ibug = 0;
    cv::Point3d model;
};
/// The points the reference fits: the four eye corners, the nose tip and the five points of the
/// nose base (FG-NET has no midline nose-bridge points; pupils, lids, brows, mouth and outline
/// are left out because they move on the skull).
[[nodiscard]] std::span<const RigidPoint> rigid_points();

/// Pinhole camera: focal length and principal point in pixels.
struct Camera {
    double f = 0;
    double cx = 0;
    double cy = 0;
    /// f = the image width, the principal point the image centre ((w-1)/2, (h-1)/2 in the
    /// pixel-index convention).
    [[nodiscard]] static Camera for_image(int width, int height);
};

/// Face-axis rotation of given angles, Ry(yaw) Rx(pitch) Rz(roll).
[[nodiscard]] cv::Matx33d face_rotation(const Angles& a);
/// The angles of a face-axis rotation (inverse of face_rotation for |pitch| < 90 degrees).
[[nodiscard]] Angles angles_of(const cv::Matx33d& face_rotation);

struct ReferencePose {
    bool valid =
            false;  ///< false: an excluded frame, or the fit failed or does not explain the points
    Angles angles;
    double rms_px = 0;  ///< reprojection error of the rigid points
};

/// How a frame's 68 points are numbered: FG-NET's Talking Face annotation, or iBUG-300W's (dlib's
/// 68-point model, written by dlib_points).
enum class Numbering { fgnet, ibug };

struct ReferenceOptions {
    Numbering numbering = Numbering::fgnet;
    std::size_t zero_frame = 0;        ///< the frame whose pose is zero
    double max_rms_px = 6.0;           ///< a fit with a larger reprojection error is not valid
    std::vector<std::size_t> exclude;  ///< frames known to be mis-annotated
    std::vector<int> leave_out;        ///< FG-NET indices of rigid points not fitted (sensitivity)
};

/// The pose of every frame relative to the zero frame: each frame is fitted on its own
/// (cv::solvePnP, iterative, started from the zero frame's fit), so no frame leans on the last.
/// Throws fap::InputError when the zero frame is out of range, excluded or cannot be fitted, and
/// fap::UsageError when `leave_out` names no rigid point or leaves fewer than six.
[[nodiscard]] std::vector<ReferencePose> reference_poses(const std::vector<Landmarks>& frames,
                                                         const Camera& camera,
                                                         const ReferenceOptions& options = {});

/// The head's rotation against the camera in one frame (face axes; zero faces the camera
/// squarely), from the same fit; nullopt when the points do not fit the mean face. A neutral frame
/// that is not square to the camera is what a tracker that takes its neutral as zero must model.
[[nodiscard]] std::optional<Angles> camera_pose(const Landmarks& frame, const Camera& camera,
                                                Numbering numbering = Numbering::fgnet,
                                                double max_rms_px = 6.0);

/// A frame range [first, last], both included.
struct FrameRange {
    std::size_t first = 0;
    std::size_t last = 0;
};
/// "A-B" (A <= B); throws fap::UsageError naming the text otherwise.
[[nodiscard]] FrameRange parse_frame_range(const std::string& text);

/// One axis of a candidate (a tracker's pose, NaN where it has none) against the reference.
struct AxisFigures {
    std::size_t n = 0;                  ///< frames where both have a value
    double r = NAN;                     ///< Pearson correlation
    double mean_abs = NAN;              ///< mean |candidate - reference|, degrees
    double bias = NAN;                  ///< mean (candidate - reference), degrees
    std::size_t longest_hold = 0;       ///< most consecutive frames with the same candidate value
    std::size_t longest_hold_from = 0;  ///< its first frame
};
/// `reference` and `candidate` are per frame (index = frame); frames outside `range` or beyond
/// either series are left out.
[[nodiscard]] AxisFigures compare_axis(std::span<const double> reference,
                                       std::span<const double> candidate, FrameRange range);

/// Frame-to-frame noise of a series over `range`, degrees: the robust standard deviation
/// (1.4826 x median absolute value) of the second difference a[k] - (a[k-1] + a[k+1]) / 2, over
/// the frames whose three neighbours have values, divided by sqrt(1.5) so that it is the noise of
/// one frame when the noise is white. Smooth motion cancels, so it measures the still stretches
/// and the jitter on top of slow motion. NaN without such frames.
[[nodiscard]] double frame_noise(std::span<const double> series, FrameRange range);

}  // namespace fap::eval
