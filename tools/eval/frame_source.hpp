// SPDX-License-Identifier: MIT
// The frames of a video file or of a folder of images, for the comparison tools (eval_transfer,
// dlib_points).
#pragma once

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "fap/error.hpp"
#include "fap/stderr_capture.hpp"

namespace fap::eval {

/// A video file or a folder of images (sorted by name), read in order.
class FrameSource {
public:
    explicit FrameSource(const std::string& path) : path_(path) {
        namespace fs = std::filesystem;
        if (fs::is_directory(path)) {
            for (const auto& e : fs::directory_iterator(path)) {
                std::string ext = e.path().extension().string();
                std::transform(ext.begin(), ext.end(), ext.begin(),
                               [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
                if (e.is_regular_file() &&
                    (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp")) {
                    files_.push_back(e.path().string());
                }
            }
            std::sort(files_.begin(), files_.end());
            if (files_.empty()) {
                throw fap::InputError("no images (.png, .jpg, .bmp) in the folder '" + path + "'");
            }
        } else if (!fs::is_regular_file(path)) {
            throw fap::InputError("cannot open '" + path + "': no such file or folder");
        } else {
            // OpenCV's backends print their own lines on a file they cannot read.
            fap::StderrCapture library_lines;
            if (!cap_.open(path) || !cap_.isOpened()) {
                const std::string why = fap::first_line(library_lines.text());
                throw fap::InputError("cannot open '" + path + "' as a video" +
                                      (why.empty() ? std::string() : " (" + why + ")"));
            }
        }
    }
    /// Skips one frame; false at the end.
    bool skip() {
        if (!files_.empty()) {
            return next_++ < files_.size();
        }
        return cap_.grab();
    }
    /// The next frame (BGR), or an empty Mat at the end.
    cv::Mat read() {
        cv::Mat frame;
        if (!files_.empty()) {
            if (next_ < files_.size()) {
                frame = cv::imread(files_[next_], cv::IMREAD_COLOR);
                if (frame.empty()) {
                    throw fap::InputError("cannot read '" + files_[next_] + "' as an image");
                }
                ++next_;
            }
        } else {
            cap_.read(frame);
        }
        return frame;
    }
    [[nodiscard]] const std::string& path() const { return path_; }

private:
    std::string path_;
    cv::VideoCapture cap_;
    std::vector<std::string> files_;
    std::size_t next_ = 0;
};

}  // namespace fap::eval
