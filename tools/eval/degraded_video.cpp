// SPDX-License-Identifier: MIT
#include "degraded_video.hpp"

#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
}

namespace tracker::test {

namespace {

constexpr double kDimGain = 0.30;
constexpr double kDimGamma = 1.8;
constexpr int kH264BitRate = 64'000;  // bit/s: an ISDN video call (H.320), a starved link
constexpr double kNoiseSigma = 10;
constexpr double kRollDeg = 8;

}  // namespace

const std::vector<Degradation>& degradations() {
    using K = DegradationKind;
    static const std::vector<Degradation> kDegradations{
            {"clean", K::Clean, "the video as decoded"},
            {"dim", K::Dim, "dim room: 255 * 0.30 * (v / 255)^1.8, 8-bit (white -> 76)"},
            {"compressed", K::Compressed,
             "low-bit-rate H.264: libx264 at 64 kbit/s, constant rate, one intra frame every "
             "10 s, no B frames"},
            {"noise", K::Noise, "sensor noise: Gaussian, sigma 10 gray levels, fixed seed"},
            {"large", K::Scale, "face twice as large: frame upscaled 2x (720x576, bilinear)", 2.0},
            {"near", K::Scale,
             "face 1.3x as large: frame upscaled (468x374, bilinear; franck's IOD 57 -> 74 px)",
             1.3},
            {"small", K::Scale, "face at 2/3 size: frame downscaled (240x192, area)", 2.0 / 3.0},
            {"roll8", K::Roll,
             "head roll: frame rotated 8 degrees counter-clockwise about the face centre"},
            {"absence", K::Absence,
             "face gone 2 s: 50 black frames inserted once in each half (franck: before frames "
             "1000 and 3500)"},
    };
    return kDegradations;
}

/// An H.264 encoder and decoder in a loop: each frame comes back as a video-call receiver sees it.
/// zerolatency and no B frames: one packet per frame, decoded at once.
class FrameDegrader::H264 {
public:
    explicit H264(cv::Size size) {
        av_log_set_level(AV_LOG_ERROR);  // not x264's banner on every run
        const AVCodec* enc = avcodec_find_encoder_by_name("libx264");
        const AVCodec* dec = avcodec_find_decoder(AV_CODEC_ID_H264);
        if (enc == nullptr || dec == nullptr) {
            throw std::runtime_error("libavcodec has no libx264 encoder or H.264 decoder");
        }
        enc_ = avcodec_alloc_context3(enc);
        enc_->width = size.width;
        enc_->height = size.height;
        enc_->pix_fmt = AV_PIX_FMT_YUV420P;
        enc_->time_base = AVRational{1, 25};
        enc_->framerate = AVRational{25, 1};
        enc_->bit_rate = kH264BitRate;
        enc_->rc_max_rate = kH264BitRate;
        enc_->rc_buffer_size = kH264BitRate;  // 1 s of buffer: a constant-rate link

        enc_->gop_size = 250;
        enc_->max_b_frames = 0;
        enc_->thread_count = 1;  // deterministic
        av_opt_set(enc_->priv_data, "preset", "veryfast", 0);
        av_opt_set(enc_->priv_data, "tune", "zerolatency", 0);
        dec_ = avcodec_alloc_context3(dec);
        dec_->thread_count = 1;
        if (avcodec_open2(enc_, enc, nullptr) < 0 || avcodec_open2(dec_, dec, nullptr) < 0) {
            throw std::runtime_error("cannot open the libx264 encoder or the H.264 decoder");
        }
        in_ = av_frame_alloc();
        in_->format = AV_PIX_FMT_YUV420P;
        in_->width = size.width;
        in_->height = size.height;
        if (av_frame_get_buffer(in_, 0) < 0) {
            throw std::runtime_error("cannot allocate an H.264 input frame");
        }
        for (int plane = 1; plane < 3; ++plane) {  // gray: neutral chroma
            std::memset(in_->data[plane], 128,
                        static_cast<std::size_t>(in_->linesize[plane] * ((size.height + 1) / 2)));
        }
        out_ = av_frame_alloc();
        packet_ = av_packet_alloc();
    }
    ~H264() {
        av_packet_free(&packet_);
        av_frame_free(&out_);
        av_frame_free(&in_);
        avcodec_free_context(&dec_);
        avcodec_free_context(&enc_);
    }
    H264(const H264&) = delete;
    H264& operator=(const H264&) = delete;

    void apply(const cv::Mat& gray, cv::Mat& result) {
        if (av_frame_make_writable(in_) < 0) {
            throw std::runtime_error("H.264 input frame is not writable");
        }
        const cv::Mat luma(gray.rows, gray.cols, CV_8UC1, in_->data[0],
                           static_cast<std::size_t>(in_->linesize[0]));
        gray.copyTo(luma);
        in_->pts = pts_++;
        bool decoded = false;
        if (avcodec_send_frame(enc_, in_) < 0) {
            throw std::runtime_error("H.264 encoding failed");
        }
        while (avcodec_receive_packet(enc_, packet_) == 0) {
            const int sent = avcodec_send_packet(dec_, packet_);
            av_packet_unref(packet_);
            if (sent < 0) {
                throw std::runtime_error("H.264 decoding failed");
            }
            while (avcodec_receive_frame(dec_, out_) == 0) {
                const cv::Mat y(out_->height, out_->width, CV_8UC1, out_->data[0],
                                static_cast<std::size_t>(out_->linesize[0]));
                y.copyTo(result);
                decoded = true;
            }
        }
        if (!decoded) {
            throw std::runtime_error("H.264 round trip returned no frame for frame " +
                                     std::to_string(in_->pts) + " (codec delay)");
        }
    }

private:
    AVCodecContext* enc_ = nullptr;
    AVCodecContext* dec_ = nullptr;
    AVFrame* in_ = nullptr;
    AVFrame* out_ = nullptr;
    AVPacket* packet_ = nullptr;
    std::int64_t pts_ = 0;
};

FrameDegrader::FrameDegrader(const Degradation& d, cv::Size source_size, cv::Point2f face_centre)
    : kind_(d.kind), size_(source_size), rng_(0x5eed) {
    switch (kind_) {
        case DegradationKind::Scale: {
            const double s = d.scale;
            size_ = cv::Size(static_cast<int>(std::lround(source_size.width * s)),
                             static_cast<int>(std::lround(source_size.height * s)));
            // cv::resize maps pixel centres: x' + 0.5 = s (x + 0.5).
            const double sx = static_cast<double>(size_.width) / source_size.width;
            const double sy = static_cast<double>(size_.height) / source_size.height;
            geometry_ = cv::Matx23d(sx, 0, 0.5 * sx - 0.5, 0, sy, 0.5 * sy - 0.5);
            break;
        }
        case DegradationKind::Roll:
            geometry_ = cv::getRotationMatrix2D_(face_centre, kRollDeg, 1.0);
            break;
        case DegradationKind::Dim:
            lut_.create(1, 256, CV_8U);
            for (int v = 0; v < 256; ++v) {
                lut_.at<uchar>(v) =
                        cv::saturate_cast<uchar>(255.0 * kDimGain * std::pow(v / 255.0, kDimGamma));
            }
            break;
        case DegradationKind::Compressed:
            h264_ = std::make_unique<H264>(source_size);
            break;
        case DegradationKind::Clean:
        case DegradationKind::Noise:
        case DegradationKind::Absence:
            break;
    }
}

FrameDegrader::~FrameDegrader() = default;
FrameDegrader::FrameDegrader(FrameDegrader&&) noexcept = default;
FrameDegrader& FrameDegrader::operator=(FrameDegrader&&) noexcept = default;

void FrameDegrader::apply(const cv::Mat& gray, cv::Mat& out) {
    switch (kind_) {
        case DegradationKind::Clean:
        case DegradationKind::Absence:
            gray.copyTo(out);
            return;
        case DegradationKind::Dim:
            cv::LUT(gray, lut_, out);
            return;
        case DegradationKind::Compressed:
            h264_->apply(gray, out);
            return;
        case DegradationKind::Noise:
            noise_.create(gray.size(), CV_32F);
            rng_.fill(noise_, cv::RNG::NORMAL, 0, kNoiseSigma);
            gray.convertTo(work_, CV_32F);
            work_ += noise_;
            work_.convertTo(out, CV_8U);
            return;
        case DegradationKind::Scale:
            cv::resize(gray, out, size_, 0, 0,
                       size_.width > gray.cols ? cv::INTER_LINEAR : cv::INTER_AREA);
            return;
        case DegradationKind::Roll:
            cv::warpAffine(gray, out, cv::Mat(geometry_), size_, cv::INTER_LINEAR,
                           cv::BORDER_REPLICATE);
            return;
    }
}

std::vector<cv::Point2f> FrameDegrader::map(const std::vector<cv::Point2f>& pts) const {
    std::vector<cv::Point2f> out;
    cv::transform(pts, out, cv::Mat(geometry_));
    return out;
}

}  // namespace tracker::test
