// SPDX-License-Identifier: MIT
// PNG-directory and video-file sinks that only appear under their final name when complete.
#include "frame_sink.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <system_error>
#include <vector>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/media/video_file_writer.hpp"

namespace player::detail {
namespace fs = std::filesystem;
namespace {

std::string lower_ext(const fs::path& p) {
    std::string e = p.extension().string();
    std::transform(e.begin(), e.end(), e.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return e;
}

// A frame folder may be nested in folders that do not exist yet: create them.
fs::path with_parents(fs::path out) {
    std::error_code ec;
    const fs::path parent = (out.has_filename() ? out : out.parent_path()).parent_path();
    if (!parent.empty()) {
        fs::create_directories(parent, ec);
        if (ec) {
            throw fap::InputError("cannot create output directory '" + parent.string() +
                                  "': " + ec.message());
        }
    }
    return out;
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
    explicit PngDirSink(const fs::path& out) : dir_(with_parents(out), fap::OutputKind::Folder) {
        const fs::path& target = dir_.target();
        if (fs::exists(target) && (!fs::is_directory(target) || !only_frames(target))) {
            throw fap::InputError("--out '" + target.string() +
                                  "' exists and is not a directory of frame_*.png files; "
                                  "choose a new or empty directory");
        }
        std::error_code ec;
        fs::create_directory(dir_.temp_path(), ec);
        if (ec) {
            throw fap::InputError("cannot create output directory '" + dir_.temp_path().string() +
                                  "': " + ec.message());
        }
    }
    void write(const cv::Mat& bgr) override {
        const fs::path p = next_path();
        // Level 1: frames are large and many; size matters less than time. Encoded in memory and
        // written here, so a full disk is one error of ours (not libpng's line on stderr too).
        if (!cv::imencode(".png", bgr, png_, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
            throw fap::InputError("cannot write '" + p.string() + "': PNG encoding failed");
        }
        std::ofstream f(p, std::ios::binary);
        f.write(reinterpret_cast<const char*>(png_.data()),
                static_cast<std::streamsize>(png_.size()));
        f.close();
        if (!f) {
            throw fap::InputError("cannot write '" + dir_.target().string() + "': writing '" +
                                  p.string() + "' failed (disk full?)");
        }
        last_ = p;
    }
    // A repeated frame is a hard link to the last file (a copy where links fail): encoding the
    // same PNG again made a slow player slower still, and its video fell off the wall clock.
    void repeat_last(const cv::Mat& bgr) override {
        if (last_.empty()) {
            write(bgr);
            return;
        }
        const fs::path p = next_path();
        std::error_code ec;
        fs::create_hard_link(last_, p, ec);
        if (ec) {
            ec.clear();
            fs::copy_file(last_, p, ec);
        }
        if (ec) {
            throw fap::InputError("cannot write '" + p.string() + "': " + ec.message());
        }
    }
    void commit() override {
        // Checked in the constructor: an existing folder holds only our old frames.
        std::error_code ec;
        fs::remove_all(dir_.target(), ec);
        if (ec) {
            throw fap::InputError("cannot replace '" + dir_.target().string() +
                                  "': " + ec.message());
        }
        dir_.commit();
    }

private:
    fs::path next_path() {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%05d.png", index_++);
        return dir_.temp_path() / name;
    }

    fap::AtomicOutput dir_;
    int index_ = 0;
    fs::path last_;                   // the last frame encoded
    std::vector<unsigned char> png_;  // reused
};

// Only .mp4 / .avi reach here (is_video_path); the player's sizes are even (player_options).
class VideoSink final : public FrameSink {
public:
    VideoSink(const fs::path& out, int width, int height, double fps)
        : file_(out, cv::Size(width, height), fps) {}
    void write(const cv::Mat& bgr) override { file_.write(bgr); }
    void finish() override { file_.finish(); }
    void commit() override { file_.commit(); }

private:
    fap::media::VideoFileWriter file_;
};

// --out -: YUV4MPEG2 on standard output, as ffmpeg's yuv4mpegpipe writes it (4:2:0, BT.601
// limited range: OpenCV's I420), a FRAME per tick, so `| ffmpeg -i -` or `| ffprobe -i -` read
// it with no size or rate on their command line. A reader that goes away ends the run (closed()),
// not the process (SIGPIPE is ignored while the sink lives).
class Y4mStdoutSink final : public FrameSink {
public:
    Y4mStdoutSink(int width, int height, double fps) : old_sigpipe_(std::signal(SIGPIPE, SIG_IGN)) {
        const bool whole = std::abs(fps - std::round(fps)) < 1e-9;
        const long num = whole ? std::lround(fps) : std::lround(fps * 1000);
        const long den = whole ? 1 : 1000;
        const std::string header = "YUV4MPEG2 W" + std::to_string(width) + " H" +
                                   std::to_string(height) + " F" + std::to_string(num) + ":" +
                                   std::to_string(den) +
                                   " Ip A1:1 C420jpeg XYSCSS=420JPEG XCOLORRANGE=LIMITED\n";
        put(header.data(), header.size());
    }
    ~Y4mStdoutSink() override { std::signal(SIGPIPE, old_sigpipe_); }
    Y4mStdoutSink(const Y4mStdoutSink&) = delete;
    Y4mStdoutSink& operator=(const Y4mStdoutSink&) = delete;

    void write(const cv::Mat& bgr) override {
        cv::cvtColor(bgr, yuv_, cv::COLOR_BGR2YUV_I420);
        put_frame();
    }
    void repeat_last(const cv::Mat& bgr) override {
        if (yuv_.empty()) {
            write(bgr);
            return;
        }
        put_frame();
    }
    void commit() override {}
    [[nodiscard]] bool closed() const override { return closed_; }

private:
    void put_frame() {
        static constexpr char kFrame[] = "FRAME\n";
        put(kFrame, sizeof kFrame - 1);
        put(yuv_.data, yuv_.total() * yuv_.elemSize());
    }
    void put(const void* data, std::size_t size) {
        const char* p = static_cast<const char*>(data);
        while (size > 0 && !closed_) {
            const ssize_t n = ::write(STDOUT_FILENO, p, size);
            if (n < 0 && errno == EINTR) {
                continue;
            }
            if (n < 0 && errno == EPIPE) {
                closed_ = true;
                return;
            }
            if (n <= 0) {
                throw fap::InputError(std::string("--out -: cannot write to standard output: ") +
                                      std::strerror(errno));
            }
            p += n;
            size -= static_cast<std::size_t>(n);
        }
    }

    void (*old_sigpipe_)(int);
    cv::Mat yuv_;  // the last frame, I420
    bool closed_ = false;
};

}  // namespace

bool is_video_path(const fs::path& out) {
    const std::string e = lower_ext(out);
    return e == ".mp4" || e == ".avi";
}

std::unique_ptr<FrameSink> make_frame_sink(const fs::path& out, int width, int height, double fps) {
    if (out == "-") {
        return std::make_unique<Y4mStdoutSink>(width, height, fps);
    }
    if (is_video_path(out)) {
        return std::make_unique<VideoSink>(out, width, height, fps);
    }
    return std::make_unique<PngDirSink>(out);
}

}  // namespace player::detail
