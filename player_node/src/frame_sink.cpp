// SPDX-License-Identifier: MIT
// PNG-directory and OpenCV VideoWriter sinks that only appear under their final name when complete.
#include "frame_sink.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <system_error>

#include "fap/error.hpp"

namespace player::detail {
namespace fs = std::filesystem;
namespace {

std::string lower_ext(const fs::path& p) {
    std::string e = p.extension().string();
    std::transform(e.begin(), e.end(), e.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return e;
}

fs::path temp_sibling(const fs::path& out, const std::string& suffix) {
    const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
    return parent /
           ("." + out.filename().string() + ".partial-" + std::to_string(::getpid()) + suffix);
}

bool only_frames(const fs::path& dir) {
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        if (!e.is_regular_file() || name.rfind("frame_", 0) != 0 ||
            e.path().extension() != ".png") {
            return false;
        }
    }
    return true;
}

class PngDirSink final : public FrameSink {
public:
    explicit PngDirSink(fs::path out) : out_(std::move(out)), tmp_(temp_sibling(out_, "")) {
        if (fs::exists(out_) && (!fs::is_directory(out_) || !only_frames(out_))) {
            throw fap::InputError("--out '" + out_.string() +
                                  "' exists and is not a directory of frame_*.png files; "
                                  "choose a new or empty directory");
        }
        std::error_code ec;
        fs::create_directories(tmp_, ec);
        if (ec) {
            throw fap::InputError("cannot create output directory '" + tmp_.string() +
                                  "': " + ec.message());
        }
    }
    ~PngDirSink() override {
        std::error_code ec;
        fs::remove_all(tmp_, ec);
    }
    void write(const cv::Mat& bgr) override {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%05d.png", index_++);
        const fs::path p = tmp_ / name;
        // Level 1: frames are large and many; size matters less than time.
        if (!cv::imwrite(p.string(), bgr, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
            throw fap::InputError("cannot write '" + p.string() + "'");
        }
    }
    void commit() override {
        if (fs::exists(out_)) {
            fs::remove_all(out_);  // checked in the constructor: only our old frames
        }
        fs::rename(tmp_, out_);
    }

private:
    fs::path out_;
    fs::path tmp_;
    int index_ = 0;
};

class VideoSink final : public FrameSink {
public:
    VideoSink(fs::path out, int width, int height, double fps)
        : out_(std::move(out)), tmp_(temp_sibling(out_, out_.extension().string())) {
        const std::string ext = lower_ext(out_);
        const cv::Size size(width, height);
        if (ext == ".avi") {
            writer_.open(tmp_.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                         fps, size);
        } else {
            // H.264 when FFmpeg has an encoder for it, MPEG-4 part 2 otherwise.
            writer_.open(tmp_.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'),
                         fps, size);
            if (!writer_.isOpened()) {
                writer_.open(tmp_.string(), cv::CAP_FFMPEG,
                             cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, size);
            }
        }
        if (!writer_.isOpened()) {
            std::error_code ec;
            fs::remove(tmp_, ec);
            throw fap::InputError("cannot open a video writer for '" + out_.string() +
                                  "' (expected a writable .mp4 or .avi path)");
        }
    }
    ~VideoSink() override {
        if (writer_.isOpened()) {
            writer_.release();
        }
        std::error_code ec;
        fs::remove(tmp_, ec);
    }
    void write(const cv::Mat& bgr) override { writer_.write(bgr); }
    void commit() override {
        writer_.release();
        fs::rename(tmp_, out_);
    }

private:
    fs::path out_;
    fs::path tmp_;
    cv::VideoWriter writer_;
};

}  // namespace

bool is_video_path(const fs::path& out) {
    const std::string e = lower_ext(out);
    return e == ".mp4" || e == ".avi";
}

std::unique_ptr<FrameSink> make_frame_sink(const fs::path& out, int width, int height, double fps) {
    if (is_video_path(out)) {
        return std::make_unique<VideoSink>(out, width, height, fps);
    }
    return std::make_unique<PngDirSink>(out);
}

}  // namespace player::detail
