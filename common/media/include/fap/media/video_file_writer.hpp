// SPDX-License-Identifier: MIT
// A video file written through OpenCV/FFmpeg that appears under its name only when complete.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "fap/atomic_output.hpp"

namespace fap::media {

/// Empty when `path` has a video extension VideoFileWriter knows (.mp4 .mkv .mov .webm .avi, any
/// case); otherwise what is wrong ("unknown video extension '.xyz', expected ..."), so that a
/// command line can refuse it before the run.
[[nodiscard]] std::string video_extension_error(const std::filesystem::path& path);

/// Writes BGR frames to a temporary beside `path`; commit() checks that the file reads back whole
/// (OpenCV's writer reports no write error, a full disk included) and renames it. Destroyed
/// without commit(), it removes what it wrote. The codec follows the extension: .mp4/.mkv/.mov
/// H.264 (MPEG-4 part 2 where FFmpeg has no H.264 encoder), .webm VP8, .avi MJPG. An odd frame
/// size gets a black column / row (the encoders need even sizes and would crop without a word).
class VideoFileWriter {
public:
    /// Throws fap::InputError naming `path` for an unknown extension or when no encoder opens.
    VideoFileWriter(const std::filesystem::path& path, cv::Size size, double fps);
    void write(const cv::Mat& bgr);
    /// Closes the encoder and checks the file reads back whole (commit()'s first half, for a
    /// caller that must know every output is good before it renames any).
    void finish();
    void commit();
    [[nodiscard]] long long frames() const { return written_; }

private:
    fap::AtomicOutput file_;  // declared first: the writer is closed before it is removed
    cv::VideoWriter writer_;
    long long written_ = 0;
    cv::Size pad_;  ///< columns, rows added to make an odd frame even
    cv::Mat padded_;
    bool finished_ = false;
};

}  // namespace fap::media
