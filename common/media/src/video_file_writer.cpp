// SPDX-License-Identifier: MIT
#include "fap/media/video_file_writer.hpp"

#include <algorithm>
#include <cctype>
#include <opencv2/core.hpp>
#include <vector>

#include "fap/error.hpp"
#include "fap/media/video_check.hpp"

namespace fap::media {
namespace {

std::string lower_extension(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

std::vector<int> fourccs_for(const std::string& ext) {
    if (ext == ".mp4" || ext == ".mkv" || ext == ".mov") {
        return {cv::VideoWriter::fourcc('a', 'v', 'c', '1'),
                cv::VideoWriter::fourcc('m', 'p', '4', 'v')};
    }
    if (ext == ".webm") {
        return {cv::VideoWriter::fourcc('V', 'P', '8', '0')};
    }
    if (ext == ".avi") {
        return {cv::VideoWriter::fourcc('M', 'J', 'P', 'G')};
    }
    return {};
}

}  // namespace

std::string video_extension_error(const std::filesystem::path& path) {
    const std::string ext = lower_extension(path);
    if (!fourccs_for(ext).empty()) {
        return {};
    }
    return "unknown video extension '" + ext + "', expected .mp4, .mkv, .mov, .webm or .avi";
}

VideoFileWriter::VideoFileWriter(const std::filesystem::path& path, cv::Size size, double fps)
    : file_(path) {
    const std::vector<int> fourccs = fourccs_for(lower_extension(path));
    if (fourccs.empty()) {
        throw InputError("cannot write video '" + path.string() +
                         "': " + video_extension_error(path));
    }
    pad_ = {size.width % 2, size.height % 2};
    const cv::Size even(size.width + pad_.width, size.height + pad_.height);
    for (const int cc : fourccs) {
        try {
            if (writer_.open(file_.temp_path().string(), cv::CAP_FFMPEG, cc, fps, even, true)) {
                return;
            }
        } catch (const cv::Exception&) {
            // Try the next codec; the error below names the file if none opens.
        }
    }
    throw InputError("cannot write video '" + path.string() +
                     "': no encoder for it could be opened (FFmpeg)");
}

void VideoFileWriter::write(const cv::Mat& bgr) {
    if (pad_.width + pad_.height > 0) {
        cv::copyMakeBorder(bgr, padded_, 0, pad_.height, 0, pad_.width, cv::BORDER_CONSTANT);
        writer_.write(padded_);
    } else {
        writer_.write(bgr);
    }
    ++written_;
}

void VideoFileWriter::finish() {
    finished_ = true;
    writer_.release();
    require_video_reads_back(file_.temp_path(), file_.target(), written_);
}

void VideoFileWriter::commit() {
    if (!finished_) {
        finish();
    }
    file_.commit();
}

}  // namespace fap::media
