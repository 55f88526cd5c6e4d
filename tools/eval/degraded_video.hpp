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

enum class DegradationKind { Clean, Dim, Compressed, Noise, Scale, Roll, Absence, Drawn };

/// The settings of a condition drawn from a family (condition_families.hpp), applied in camera
/// order: colour gains on the BGR frame, gray, defocus, exposure, gamma, contrast, sensor noise,
/// then one codec round trip. Each member at its default does nothing.
struct DrawnSettings {
    double gain_b = 1, gain_g = 1, gain_r = 1;      ///< white balance / colour cast (BGR gains)
    double defocus_px = 0;                          ///< disc blur radius, source pixels
    double exposure_gain = 1, exposure_offset = 0;  ///< v' = gain v + offset, clipped to 0..255
    double gamma = 1;                               ///< v' = 255 (v / 255)^gamma
    double contrast = 1;                            ///< v' = 128 + contrast (v - 128)
    double noise_sigma = 0;                         ///< Gaussian, gray levels
    std::string codec;    ///< "" (none), "h264" (libx264), "vp8" (libvpx) or "jpeg"
    int bit_rate = 0;     ///< h264 / vp8: constant bit rate (bit/s); 0 = constant quantiser
    int quantiser = 0;    ///< h264 qp (0-51), vp8 q (0-63), jpeg quality (1-100)
    int frame_step = 1;   ///< 2: every second source frame only (half the frame rate)
    int frame_phase = 0;  ///< which of them (0 or 1; frame 0, the init frame, is always fed)
};

struct Degradation {
    std::string name;  ///< "dim", ...: the name on the command line and in the tables
    DegradationKind kind;
    std::string what;       ///< the settings, in words
    double scale = 1;       ///< Scale: the frame's (and the face's) size against the source
    DrawnSettings drawn{};  ///< Drawn: what was drawn
    std::string family{};   ///< Drawn: the family it was drawn from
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
    /// The same from the colour frame (CV_8UC3, BGR): a colour cast acts before it turns gray.
    void apply_bgr(const cv::Mat& bgr, cv::Mat& out);
    /// Whether source frame `frame` reaches the tracker (a halved frame rate drops every second).
    [[nodiscard]] bool feeds(int frame) const {
        return frame == 0 || frame_step_ <= 1 || frame % frame_step_ == frame_phase_;
    }
    /// Source-frame points in degraded-frame pixels (the same transform as the frames).
    [[nodiscard]] std::vector<cv::Point2f> map(const std::vector<cv::Point2f>& pts) const;

private:
    class Codec;
    void apply_drawn(const cv::Mat& gray, cv::Mat& out);
    DegradationKind kind_;
    DrawnSettings drawn_{};
    int frame_step_ = 1, frame_phase_ = 0;
    cv::Mat disc_;
    cv::Size size_;
    cv::Matx23d geometry_{1, 0, 0, 0, 1, 0};
    cv::Mat lut_;
    cv::RNG rng_;
    cv::Mat noise_, work_, work_blur_, colour_gray_;
    std::unique_ptr<Codec> codec_;
};

}  // namespace tracker::test
