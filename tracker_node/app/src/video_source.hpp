// SPDX-License-Identifier: MIT
// Frame sources for tracker_node: a video file, a camera or a folder of images, via OpenCV videoio.
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace tracker::app {

/// A sequence of BGR frames. Not thread-safe; one reader.
class VideoSource {
public:
    virtual ~VideoSource() = default;
    /// Next frame into `bgr` (CV_8UC3). False at the end of the input.
    /// Throws fap::InputError if a frame of an image folder cannot be decoded.
    [[nodiscard]] virtual bool read(cv::Mat& bgr) = 0;
    /// Frames per second the source declares; 0 when unknown (image folders, some cameras).
    [[nodiscard]] virtual double fps() const = 0;
    /// Number of frames when known, else -1.
    [[nodiscard]] virtual long frame_count() const = 0;
    /// What was opened, for logs: "video 'x.webm' (360x288, 25 fps, FFMPEG)".
    [[nodiscard]] virtual std::string describe() const = 0;
};

/// Opens `spec`: "camera:N", a folder (its .png/.jpg/.jpeg/.bmp/.ppm/.pgm/.tif/.tiff files,
/// sorted by name) or a video file. Decodes the first frame to prove the source works (it is
/// returned again by the first read()). Throws fap::InputError naming the source and the reason,
/// e.g. "cannot open video 'x.mp4': no such file".
[[nodiscard]] std::unique_ptr<VideoSource> open_video_source(const std::string& spec);

/// The image files of folder `dir`, sorted by name (helper of open_video_source, for tests).
[[nodiscard]] std::vector<std::filesystem::path> list_image_files(const std::filesystem::path& dir);

}  // namespace tracker::app
