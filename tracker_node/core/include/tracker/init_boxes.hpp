// SPDX-License-Identifier: MIT
// The initialisation boxes of the first (neutral, frontal) frame, their JSON form and auto-init.
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace tracker {

/// Pixel rectangles on the first frame, as in section 4.1 of the paper. "left" is always the
/// SUBJECT's left, which is the image RIGHT for a non-mirrored camera. Rectangles are in pixels
/// of the frame given to FaceTracker (x right, y down, top-left origin).
struct InitBoxes {
    cv::Rect left_pupil;   ///< box around the subject's left pupil/iris (image right), sized to it
    cv::Rect right_pupil;  ///< box around the subject's right pupil/iris (image left)
    cv::Rect left_brow;    ///< small box around the centre of the subject's left eyebrow
    cv::Rect right_brow;   ///< small box around the centre of the subject's right eyebrow
    cv::Rect nose;         ///< nose mask: its texture tracks global head motion
    cv::Rect mouth;        ///< whole mouth box: corner to corner, nose base to chin top
    // The mouth box split into regions (section 4.1). split_mouth_box() derives them from `mouth`.
    cv::Rect above_lip;     ///< skin between nose and upper lip (mustache region)
    cv::Rect upper_lip;     ///< upper lip
    cv::Rect lower_lip;     ///< lower lip
    cv::Rect jaw;           ///< below the lower lip (chin top)
    cv::Rect left_corner;   ///< subject's left lip corner region (image right end of the mouth)
    cv::Rect right_corner;  ///< subject's right lip corner region (image left end of the mouth)
    std::vector<cv::Rect> jaw_markers;  ///< optional small jaw markers (texture only, not tracked)
    /// The size of the frame the boxes were made on (the JSON's "frame_size"); {0, 0} unknown.
    cv::Size frame_size;
};

/// Fills the six mouth sub-regions of `boxes` from `boxes.mouth` with fixed proportions
/// (above_lip 0-25 %, upper_lip 25-50 %, lower_lip 50-75 %, jaw 75-100 % of the height; corner
/// regions the outer 20 % of the width, 25-75 % of the height). Throws InputError if mouth is
/// empty.
void split_mouth_box(InitBoxes& boxes);

/// Checks that every required box is non-empty, the pupils are left/right of each other the right
/// way (left_pupil.x > right_pupil.x), the brows above the pupils above the nose above the mouth,
/// and, when `frame_size` is non-zero, that the boxes were made for a frame of that size (their
/// own frame_size, when known) and lie inside it. Throws InputError naming the box (or the
/// sizes) and what was expected.
void validate_init_boxes(const InitBoxes& boxes, cv::Size frame_size = {});

/// Reads init boxes from JSON. Schema (version 1; every rectangle is [x, y, width, height] in
/// pixels of the first frame):
///   { "version": 1, "frame_size": [w, h],            // frame_size optional, checked when given
///     "left_pupil": R, "right_pupil": R, "left_brow": R, "right_brow": R, "nose": R, "mouth": R,
///     "above_lip": R, "upper_lip": R, "lower_lip": R, "jaw": R,        // optional: derived
///     "left_corner": R, "right_corner": R,                              // from "mouth" if absent
///     "jaw_markers": [R, ...] }                                         // optional
/// Throws InputError naming the file, the key and what was expected (missing key, wrong type,
/// negative size, malformed JSON with its byte offset).
[[nodiscard]] InitBoxes load_init_boxes(const std::filesystem::path& path);
/// Parses the JSON text of load_init_boxes; `source` names it in error messages.
[[nodiscard]] InitBoxes parse_init_boxes(const std::string& json_text,
                                         const std::string& source = "<string>");
/// Writes `boxes` as version-1 JSON (all keys), via a temporary file renamed when complete.
/// Throws InputError if the file cannot be written.
void save_init_boxes(const std::filesystem::path& path, const InitBoxes& boxes,
                     cv::Size frame_size = {});
/// The JSON text save_init_boxes writes.
[[nodiscard]] std::string format_init_boxes(const InitBoxes& boxes, cv::Size frame_size = {});

/// Finds the face automatically on a frontal, neutral CV_8UC1 frame: OpenCV's Haar face cascade
/// (Debian opencv-data), in it the pair of dark round blobs (pupil energy) that best fits an eye
/// layout, then the other boxes from face proportions. `cascade_dir` defaults to
/// /usr/share/opencv4/haarcascades (env FAP_HAAR_DIR overrides). Returns nullopt if no face (or no
/// plausible eye pair) is found; throws InputError if the cascade cannot be loaded or `gray` is
/// not a non-empty CV_8UC1 image.
[[nodiscard]] std::optional<InitBoxes> auto_init(const cv::Mat& gray,
                                                 const std::filesystem::path& cascade_dir = {});

/// Chooses the frame auto-init starts the tracker on, from the first frames of a video. A
/// frame's boxes (auto_init) are trusted when the frames after it agree: auto_init on every
/// second frame gives a constellation (both pupils and the mouth), and the first frame that
/// starts a run of kChainSteps such steps, each point moving at most kMaxStep of the eye distance
/// a step (or all three together by up to kMaxShift, each within kMaxStep of their common move),
/// is chosen. A smeared first frame (a constant-rate encoder starves its first I-frame,
/// a camera still adjusting its exposure) gives a constellation beside the face (a brow or eye
/// corner for a pupil) that the sharper frames after it do not repeat, so the tracker starts a
/// few frames later on a frame whose eyes are its eyes. A sampled frame that repeats the last
/// sample (an encoder sending no update) is passed over: a repeated picture cannot confirm
/// itself. A sharp frame 0 whose face holds still is chosen after kChainSteps * 2 + 1 frames. When
/// no run is long enough within kWindow frames (the head moving all the time), the start of the
/// longest run is chosen (the earliest of equals); when no frame shows a face, none is.
class AutoInitPicker {
public:
    static constexpr int kChainSteps = 4;    ///< consistent steps a chosen frame starts
    static constexpr int kSampleEvery = 2;   ///< auto_init on every second frame
    static constexpr int kWindow = 50;       ///< frames offered at most (2 s at 25 fps)
    static constexpr float kMaxStep = 0.1f;  ///< a point's largest move a step, eye distances
    /// Or, a head moving fast: the three points' common move a step at most this, and each
    /// point within kMaxStep of it.
    static constexpr float kMaxShift = 0.2f;
    /// A sampled frame within this mean absolute difference (gray levels) of the last sample
    /// repeats it and is passed over: it neither confirms nor breaks a run.
    static constexpr double kSameFrame = 0.5;

    /// `cascade_dir` as auto_init's. Throws InputError if the cascade cannot be loaded.
    explicit AutoInitPicker(const std::filesystem::path& cascade_dir = {});
    ~AutoInitPicker();
    AutoInitPicker(AutoInitPicker&&) noexcept;
    AutoInitPicker& operator=(AutoInitPicker&&) noexcept;
    AutoInitPicker(const AutoInitPicker&) = delete;
    AutoInitPicker& operator=(const AutoInitPicker&) = delete;

    /// Offers the next frame (CV_8UC1, the frames in order). Returns true once the choice is
    /// made (then or before); later offers change nothing. Throws InputError like auto_init.
    bool offer(const cv::Mat& gray);
    /// No more frames come (the input ended): the choice is made from those offered.
    void finish();
    [[nodiscard]] bool decided() const;
    /// Index (0-based, among the offered frames) of the chosen frame; -1 when no frame showed a
    /// face, or before the choice.
    [[nodiscard]] int frame() const;
    /// auto_init's boxes on the chosen frame (nullopt as frame() is -1).
    [[nodiscard]] const std::optional<InitBoxes>& boxes() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace tracker
