// SPDX-License-Identifier: MIT
// Where rendered frames go: a PNG directory or a video file, written through a fap::AtomicOutput.
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>

namespace player::detail {

/// Receives BGR frames; finish() completes and checks the output, commit() moves it to its final
/// name. Destroyed without commit() it removes what it wrote.
class FrameSink {
public:
    virtual ~FrameSink() = default;
    virtual void write(const cv::Mat& bgr) = 0;
    /// The last frame written, once more (a live player's missed tick).
    virtual void repeat_last(const cv::Mat& bgr) { write(bgr); }
    /// Closes and checks what was written (commit()'s first half; a no-op for a folder).
    virtual void finish() {}
    virtual void commit() = 0;
    /// True once the output's reader went away (--out - into a closed pipe): the run ends.
    [[nodiscard]] virtual bool closed() const { return false; }
};

/// .mp4 / .avi -> video (avc1 or mp4v / MJPG), "-" -> YUV4MPEG2 on standard output, anything
/// else -> directory of frame_%05d.png.
/// Throws fap::InputError when the output cannot be created.
[[nodiscard]] std::unique_ptr<FrameSink> make_frame_sink(const std::filesystem::path& out,
                                                         int width, int height, double fps);

/// True when `out` names a video file (by extension).
[[nodiscard]] bool is_video_path(const std::filesystem::path& out);

}  // namespace player::detail
