// SPDX-License-Identifier: MIT
#include "fap/media/video_file_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <opencv2/core.hpp>
#include <vector>

#include "fap/error.hpp"
#include "fap/media/video_check.hpp"
#include "fap/stderr_capture.hpp"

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

// Why no file can be created at `path` (e.g. "Permission denied"), or "" when one can: creates
// it and removes it again.
std::string cannot_create(const std::filesystem::path& path) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) {
        return std::strerror(errno);
    }
    ::close(fd);
    ::unlink(path.c_str());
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
    // FFmpeg says only that no encoder opened when the folder takes no new file (read-only,
    // not ours): find out first, so the message says why.
    if (const std::string why = cannot_create(file_.temp_path()); !why.empty()) {
        const std::filesystem::path folder = path.parent_path().empty() ? "." : path.parent_path();
        throw InputError("cannot write video '" + path.string() + "': cannot create a file in '" +
                         folder.string() + "' (" + why + ")");
    }
    pad_ = {size.width % 2, size.height % 2};
    const cv::Size even(size.width + pad_.width, size.height + pad_.height);
    // OpenCV's FFmpeg backend prints its own lines on the way (a codec tag it falls back from for
    // .webm, an encoder it cannot open): caught, so the error below is the one line.
    StderrCapture library_lines;
    for (const int cc : fourccs) {
        try {
            if (writer_.open(file_.temp_path().string(), cv::CAP_FFMPEG, cc, fps, even, true)) {
                return;
            }
        } catch (const cv::Exception&) {
            // Try the next codec; the error below names the file if none opens.
        }
    }
    const std::string said = first_line(library_lines.text());
    throw InputError("cannot write video '" + path.string() +
                     "': no encoder for it could be opened (FFmpeg" +
                     (said.empty() ? std::string() : ": " + said) + ")");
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
