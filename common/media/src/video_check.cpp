// SPDX-License-Identifier: MIT
#include "fap/media/video_check.hpp"

#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "fap/error.hpp"

namespace fap::media {

void require_video_reads_back(const std::filesystem::path& written,
                              const std::filesystem::path& target, long long frames) {
    if (frames <= 0) {
        return;
    }
    cv::VideoCapture back(written.string(), cv::CAP_FFMPEG);
    std::string why;
    if (!back.isOpened()) {
        why = "it does not open as a video";
    } else if (back.get(cv::CAP_PROP_FRAME_COUNT) + 1 < static_cast<double>(frames)) {
        why = "it holds " +
              std::to_string(static_cast<long long>(back.get(cv::CAP_PROP_FRAME_COUNT))) +
              " of the " + std::to_string(frames) + " frames written";
    } else {
        // The header's count can survive a truncation: the last frame must be there too.
        cv::Mat last;
        back.set(cv::CAP_PROP_POS_FRAMES, static_cast<double>(frames - 1));
        if (!back.read(last) || last.empty() ||
            back.get(cv::CAP_PROP_POS_FRAMES) + 1 < static_cast<double>(frames)) {
            why = "its last frame (" + std::to_string(frames) + " written) cannot be read back";
        }
    }
    if (!why.empty()) {
        throw InputError("cannot write '" + target.string() + "': '" + written.string() +
                         "': " + why + " (disk full?)");
    }
}

void quiet_library_logs(bool debug) {
    if (debug) {
        return;
    }
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
    constexpr int kNoOverwrite = 0;
    ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", kNoOverwrite);  // AV_LOG_QUIET
}

}  // namespace fap::media
