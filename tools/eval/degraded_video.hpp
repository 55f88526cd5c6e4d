// SPDX-License-Identifier: MIT
// Degraded copies of a video, frame by frame, as real cameras degrade it: a dim room, low-bit-rate
// H.264, sensor noise, another face size, a head roll, the face gone for a while. Used by
// eval_robustness (and any comparison tool) so every tracker sees the very same frames.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace tracker::test {

enum class DegradationKind { Clean, Dim, Compressed, Noise, Scale, Roll, Absence };

struct Degradation {
    std::string name;  ///< "dim", ...: the name on the command line and in the tables
    DegradationKind kind;
    std::string what;  ///< the settings, in words
    double scale = 1;  ///< Scale: the frame's (and the face's) size against the source
};

/// The conditions, in table order, each at least as hard as the robustness goals ask.
const std::vector<Degradation>& degradations();

/// `absence`: this many black frames are inserted (where is the harness's choice).
inline constexpr int kAbsenceFrames = 50;  // 2 s at 25 fps

/// Degrades one condition's frames (CV_8UC1 in, CV_8UC1 out) and maps points of the source frame
/// into the degraded one. Stateful (noise generator, H.264 codec state): one per condition and
/// video, fed every frame in order; deterministic (fixed seeds, single-threaded codec).
class FrameDegrader {
public:
    /// Throws std::runtime_error if the H.264 codec cannot be opened.
    FrameDegrader(const Degradation& d, cv::Size source_size, cv::Point2f face_centre);
    ~FrameDegrader();
    FrameDegrader(FrameDegrader&&) noexcept;
    FrameDegrader& operator=(FrameDegrader&&) noexcept;

    [[nodiscard]] cv::Size size() const { return size_; }
    /// The next source frame, degraded into `out`.
    void apply(const cv::Mat& gray, cv::Mat& out);
    /// Source-frame points in degraded-frame pixels (the same transform as the frames).
    [[nodiscard]] std::vector<cv::Point2f> map(const std::vector<cv::Point2f>& pts) const;

private:
    class H264;
    DegradationKind kind_;
    cv::Size size_;
    cv::Matx23d geometry_{1, 0, 0, 0, 1, 0};
    cv::Mat lut_;
    cv::RNG rng_;
    cv::Mat noise_, work_;
    std::unique_ptr<H264> h264_;
};

}  // namespace tracker::test
