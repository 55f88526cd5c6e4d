// SPDX-License-Identifier: MIT
// VideoSource implementations; every cv::Exception and failed open becomes a fap::InputError here.
#include "video_source.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <sstream>
#include <system_error>

#include "fap/error.hpp"
#include "fap/stderr_capture.hpp"

namespace tracker::app {
namespace fs = std::filesystem;
namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

// Grey or BGRA inputs become BGR so every consumer sees one layout.
void to_bgr(cv::Mat& frame) {
    if (frame.channels() == 1) {
        cv::cvtColor(frame, frame, cv::COLOR_GRAY2BGR);
    } else if (frame.channels() == 4) {
        cv::cvtColor(frame, frame, cv::COLOR_BGRA2BGR);
    }
    if (frame.depth() != CV_8U) {
        frame.convertTo(frame, CV_8U);
    }
}

class CaptureSource final : public VideoSource {
public:
    CaptureSource(cv::VideoCapture cap, std::string what)
        : cap_(std::move(cap)), what_(std::move(what)) {
        if (!cap_.read(first_) || first_.empty()) {
            throw fap::InputError("cannot open " + what_ +
                                  ": no frame could be decoded (check the codec)");
        }
        to_bgr(first_);
    }
    bool read(cv::Mat& bgr) override {
        if (!first_.empty()) {
            bgr = first_;
            first_ = cv::Mat();
            return true;
        }
        try {
            if (!cap_.read(bgr) || bgr.empty()) {
                return false;
            }
        } catch (const cv::Exception& e) {
            throw fap::InputError("cannot read " + what_ + ": " + e.what());
        }
        to_bgr(bgr);
        return true;
    }
    double fps() const override {
        const double f = cap_.get(cv::CAP_PROP_FPS);
        return (f > 0 && f < 1000) ? f : 0;
    }
    long frame_count() const override {
        const double n = cap_.get(cv::CAP_PROP_FRAME_COUNT);
        return n > 0 ? static_cast<long>(n) : -1;
    }
    std::string describe() const override {
        std::ostringstream os;
        os << what_ << " (" << cap_.get(cv::CAP_PROP_FRAME_WIDTH) << "x"
           << cap_.get(cv::CAP_PROP_FRAME_HEIGHT) << ", " << fps() << " fps, "
           << cap_.getBackendName() << ")";
        return os.str();
    }

private:
    cv::VideoCapture cap_;
    std::string what_;
    cv::Mat first_;
};

class FolderSource final : public VideoSource {
public:
    FolderSource(fs::path dir, std::vector<fs::path> files)
        : dir_(std::move(dir)), files_(std::move(files)) {
        if (files_.empty()) {
            throw fap::InputError("cannot open image folder '" + dir_.string() +
                                  "': no .png/.jpg/.jpeg/.bmp/.ppm/.pgm/.tif files in it");
        }
        cv::Mat probe;
        if (!FolderSource::read(probe)) {
            throw fap::InputError("cannot open image folder '" + dir_.string() + "': no images");
        }
        size_ = probe.size();
        next_ = 0;
    }
    bool read(cv::Mat& bgr) override {
        if (next_ >= files_.size()) {
            return false;
        }
        const fs::path& f = files_[next_++];
        {
            const fap::StderrCapture png_warnings;  // libpng's own, on colour profiles
            bgr = cv::imread(f.string(), cv::IMREAD_COLOR);
        }
        if (bgr.empty()) {
            throw fap::InputError("cannot read image '" + f.string() + "': not a decodable image");
        }
        if (!size_.empty() && bgr.size() != size_) {
            std::ostringstream os;
            os << "image '" << f.string() << "' is " << bgr.cols << "x" << bgr.rows << ", expected "
               << size_.width << "x" << size_.height << " like the first image";
            throw fap::InputError(os.str());
        }
        return true;
    }
    double fps() const override { return 0; }
    long frame_count() const override { return static_cast<long>(files_.size()); }
    std::string describe() const override {
        std::ostringstream os;
        os << "image folder '" << dir_.string() << "' (" << files_.size() << " images, "
           << size_.width << "x" << size_.height << ")";
        return os.str();
    }

private:
    fs::path dir_;
    std::vector<fs::path> files_;
    std::size_t next_ = 0;
    cv::Size size_;
};

std::optional<int> camera_index(const std::string& spec) {
    constexpr std::string_view kPrefix = "camera:";
    if (spec.rfind(kPrefix, 0) != 0) {
        return std::nullopt;
    }
    const std::string_view digits = std::string_view(spec).substr(kPrefix.size());
    int n = -1;
    const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), n);
    if (digits.empty() || ec != std::errc() || ptr != digits.data() + digits.size() || n < 0) {
        throw fap::InputError("cannot open camera '" + spec + "': expected camera:N with N >= 0");
    }
    return n;
}

}  // namespace

std::vector<fs::path> list_image_files(const fs::path& dir) {
    static const std::vector<std::string> kExt{".png", ".jpg", ".jpeg", ".bmp",
                                               ".ppm", ".pgm", ".tif",  ".tiff"};
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir)) {
        const std::string ext = lower(entry.path().extension().string());
        if (entry.is_regular_file() && std::find(kExt.begin(), kExt.end(), ext) != kExt.end()) {
            files.push_back(entry.path());
        }
    }
    std::sort(files.begin(), files.end());
    return files;
}

std::unique_ptr<VideoSource> open_video_source(const std::string& spec) {
    if (const auto cam = camera_index(spec)) {
        cv::VideoCapture cap;
        if (!cap.open(*cam)) {
            throw fap::InputError("cannot open camera '" + spec + "': no such device or busy");
        }
        return std::make_unique<CaptureSource>(std::move(cap), "camera '" + spec + "'");
    }
    std::error_code ec;
    const fs::path path(spec);
    if (fs::is_directory(path, ec)) {
        return std::make_unique<FolderSource>(path, list_image_files(path));
    }
    if (!fs::exists(path, ec)) {
        throw fap::InputError("cannot open video '" + spec + "': no such file or folder");
    }
    if (!fs::is_regular_file(path, ec)) {
        throw fap::InputError("cannot open video '" + spec + "': not a regular file");
    }
    cv::VideoCapture cap;
    // FFmpeg only: it reads every container named here, and the GStreamer fallback printed a
    // dozen GStreamer-CRITICAL lines of its own before the error for a file that is no video.
    try {
        cap.open(spec, cv::CAP_FFMPEG);
    } catch (const cv::Exception& e) {
        throw fap::InputError("cannot open video '" + spec + "': " + e.what());
    }
    if (!cap.isOpened()) {
        throw fap::InputError("cannot open video '" + spec +
                              "': not a video OpenCV can decode (mp4, webm, avi, ...)");
    }
    return std::make_unique<CaptureSource>(std::move(cap), "video '" + spec + "'");
}

}  // namespace tracker::app
