// SPDX-License-Identifier: MIT
// Checking a video file after OpenCV's VideoWriter, which reports no write error.
#pragma once

#include <filesystem>

namespace fap::media {

/// Throws InputError "cannot write '<target>': '<written>' ... (disk full?)" unless `written`
/// (a closed video file) opens, counts the frames written (one less is accepted: containers
/// round) and its last frame, number `frames` - 1, can be read back: a full disk truncates the
/// file, and a truncated file fails this whether its header lost the count (AVI rewritten at the
/// end) or still claims every frame. Nothing to check when `frames` is 0.
void require_video_reads_back(const std::filesystem::path& written,
                              const std::filesystem::path& target, long long frames);

/// Keeps OpenCV's and FFmpeg's own stderr lines (a GStreamer warning, "moov atom not found")
/// from coming before a node's one-line error: OpenCV's log level goes to errors only, and
/// FFmpeg's to quiet (OPENCV_FFMPEG_LOGLEVEL, read when OpenCV first opens a video, unless the
/// user set it). Not when `debug`. Call it before any video is opened.
void quiet_library_logs(bool debug);

}  // namespace fap::media
