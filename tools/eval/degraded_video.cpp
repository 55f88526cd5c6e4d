// SPDX-License-Identifier: MIT
#include "degraded_video.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <opencv2/imgcodecs.hpp>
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

/// An encoder and decoder in a loop (libx264 or libvpx's VP8): each frame comes back as a
/// video-call receiver sees it. zerolatency, no B frames or lag: one packet per frame,
/// decoded at once. A frame the encoder drops (VP8 at a starved rate) repeats the last one.
class FrameDegrader::Codec {
public:
    /// `bit_rate` > 0: constant rate; else the constant quantiser `quantiser`.
    Codec(cv::Size size, const std::string& name, int bit_rate, int quantiser) {
        av_log_set_level(AV_LOG_ERROR);  // not x264's banner on every run
        const bool vp8 = name == "vp8";
        const AVCodec* enc = avcodec_find_encoder_by_name(vp8 ? "libvpx" : "libx264");
        const AVCodec* dec = avcodec_find_decoder(vp8 ? AV_CODEC_ID_VP8 : AV_CODEC_ID_H264);
        if (enc == nullptr || dec == nullptr) {
            throw std::runtime_error("libavcodec has no " + name + " encoder or decoder");
        }
        enc_ = avcodec_alloc_context3(enc);
        enc_->width = size.width;
        enc_->height = size.height;
        enc_->pix_fmt = AV_PIX_FMT_YUV420P;
        enc_->time_base = AVRational{1, 25};
        enc_->framerate = AVRational{25, 1};
        if (bit_rate > 0) {
            enc_->bit_rate = bit_rate;
            enc_->rc_max_rate = bit_rate;
            enc_->rc_buffer_size = bit_rate;  // 1 s of buffer: a constant-rate link
        }
        enc_->gop_size = 250;
        enc_->max_b_frames = 0;
        enc_->thread_count = 1;  // deterministic
        if (vp8) {
            if (bit_rate <= 0) {
                enc_->bit_rate = 4'000'000;  // no rate limit: the quantiser decides
                enc_->qmin = quantiser;
                enc_->qmax = quantiser;
            }
            // "good" at a fast speed, not "realtime": realtime adapts its speed to the wall
            // clock, and two runs then give different frames.
            av_opt_set(enc_->priv_data, "deadline", "good", 0);
            av_opt_set(enc_->priv_data, "cpu-used", "5", 0);
            av_opt_set(enc_->priv_data, "lag-in-frames", "0", 0);
            av_opt_set(enc_->priv_data, "auto-alt-ref", "0", 0);
        } else {
            av_opt_set(enc_->priv_data, "preset", "veryfast", 0);
            av_opt_set(enc_->priv_data, "tune", "zerolatency", 0);
            if (bit_rate <= 0) {
                av_opt_set(enc_->priv_data, "qp", std::to_string(quantiser).c_str(), 0);
            }
        }
        dec_ = avcodec_alloc_context3(dec);
        dec_->thread_count = 1;
        if (avcodec_open2(enc_, enc, nullptr) < 0 || avcodec_open2(dec_, dec, nullptr) < 0) {
            throw std::runtime_error("cannot open the " + name + " encoder or decoder");
        }
        in_ = av_frame_alloc();
        in_->format = AV_PIX_FMT_YUV420P;
        in_->width = size.width;
        in_->height = size.height;
        if (av_frame_get_buffer(in_, 0) < 0) {
            throw std::runtime_error("cannot allocate a " + name + " input frame");
        }
        for (int plane = 1; plane < 3; ++plane) {  // gray: neutral chroma
            std::memset(in_->data[plane], 128,
                        static_cast<std::size_t>(in_->linesize[plane] * ((size.height + 1) / 2)));
        }
        out_ = av_frame_alloc();
        packet_ = av_packet_alloc();
        repeat_last_ = vp8;
    }
    ~Codec() {
        av_packet_free(&packet_);
        av_frame_free(&out_);
        av_frame_free(&in_);
        avcodec_free_context(&dec_);
        avcodec_free_context(&enc_);
    }
    Codec(const Codec&) = delete;
    Codec& operator=(const Codec&) = delete;

    void apply(const cv::Mat& gray, cv::Mat& result) {
        if (av_frame_make_writable(in_) < 0) {
            throw std::runtime_error("codec input frame is not writable");
        }
        const cv::Mat luma(gray.rows, gray.cols, CV_8UC1, in_->data[0],
                           static_cast<std::size_t>(in_->linesize[0]));
        gray.copyTo(luma);
        in_->pts = pts_++;
        bool decoded = false;
        if (avcodec_send_frame(enc_, in_) < 0) {
            throw std::runtime_error("encoding failed");
        }
        while (avcodec_receive_packet(enc_, packet_) == 0) {
            const int sent = avcodec_send_packet(dec_, packet_);
            av_packet_unref(packet_);
            if (sent < 0) {
                throw std::runtime_error("decoding failed");
            }
            while (avcodec_receive_frame(dec_, out_) == 0) {
                const cv::Mat y(out_->height, out_->width, CV_8UC1, out_->data[0],
                                static_cast<std::size_t>(out_->linesize[0]));
                y.copyTo(last_);
                decoded = true;
            }
        }
        if (!decoded && (!repeat_last_ || last_.empty())) {
            throw std::runtime_error("codec round trip returned no frame for frame " +
                                     std::to_string(in_->pts) + " (codec delay)");
        }
        last_.copyTo(result);
    }

private:
    AVCodecContext* enc_ = nullptr;
    AVCodecContext* dec_ = nullptr;
    AVFrame* in_ = nullptr;
    AVFrame* out_ = nullptr;
    AVPacket* packet_ = nullptr;
    std::int64_t pts_ = 0;
    cv::Mat last_;
    bool repeat_last_ = false;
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
            codec_ = std::make_unique<Codec>(source_size, "h264", kH264BitRate, 0);
            break;
        case DegradationKind::Drawn: {
            drawn_ = d.drawn;
            frame_step_ = std::max(1, drawn_.frame_step);
            frame_phase_ = frame_step_ > 1 ? drawn_.frame_phase % frame_step_ : 0;
            rng_ = cv::RNG(0x5eed + static_cast<std::uint64_t>(std::hash<std::string>{}(d.name)));
            lut_.create(1, 256, CV_8U);
            for (int v = 0; v < 256; ++v) {
                double x =
                        std::clamp(drawn_.exposure_gain * v + drawn_.exposure_offset, 0.0, 255.0);
                x = 255.0 * std::pow(x / 255.0, drawn_.gamma);
                x = 128.0 + drawn_.contrast * (x - 128.0);
                lut_.at<uchar>(v) = cv::saturate_cast<uchar>(x);
            }
            if (drawn_.defocus_px > 0.25) {
                // A defocused lens: a uniform disc (anti-aliased at its rim by supersampling).
                const double r = drawn_.defocus_px;
                const int half = static_cast<int>(std::ceil(r));
                disc_.create(2 * half + 1, 2 * half + 1, CV_32F);
                for (int y = -half; y <= half; ++y) {
                    for (int x = -half; x <= half; ++x) {
                        int inside = 0;
                        for (int sy = 0; sy < 4; ++sy) {
                            for (int sx = 0; sx < 4; ++sx) {
                                const double px = x - 0.375 + 0.25 * sx;
                                const double py = y - 0.375 + 0.25 * sy;
                                inside += px * px + py * py <= r * r ? 1 : 0;
                            }
                        }
                        disc_.at<float>(y + half, x + half) = static_cast<float>(inside);
                    }
                }
                disc_ /= cv::sum(disc_)[0];
            }
            if (drawn_.codec == "h264" || drawn_.codec == "vp8") {
                codec_ = std::make_unique<Codec>(source_size, drawn_.codec, drawn_.bit_rate,
                                                 drawn_.quantiser);
            } else if (!drawn_.codec.empty() && drawn_.codec != "jpeg") {
                throw std::runtime_error("unknown codec '" + drawn_.codec + "'");
            }
            break;
        }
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
            codec_->apply(gray, out);
            return;
        case DegradationKind::Drawn:
            apply_drawn(gray, out);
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

void FrameDegrader::apply_bgr(const cv::Mat& bgr, cv::Mat& out) {
    if (kind_ == DegradationKind::Drawn &&
        (drawn_.gain_b != 1 || drawn_.gain_g != 1 || drawn_.gain_r != 1)) {
        // The camera's white balance is off: each channel has its own gain, then it turns gray.
        cv::Mat cast;
        cv::multiply(bgr, cv::Scalar(drawn_.gain_b, drawn_.gain_g, drawn_.gain_r), cast);
        cv::cvtColor(cast, colour_gray_, cv::COLOR_BGR2GRAY);
    } else {
        cv::cvtColor(bgr, colour_gray_, cv::COLOR_BGR2GRAY);
    }
    apply(colour_gray_, out);
}

void FrameDegrader::apply_drawn(const cv::Mat& gray, cv::Mat& out) {
    const cv::Mat* src = &gray;
    if (!disc_.empty()) {
        cv::filter2D(*src, work_blur_, -1, disc_, {-1, -1}, 0, cv::BORDER_REPLICATE);
        src = &work_blur_;
    }
    cv::LUT(*src, lut_, out);
    if (drawn_.noise_sigma > 0) {
        noise_.create(out.size(), CV_32F);
        rng_.fill(noise_, cv::RNG::NORMAL, 0, drawn_.noise_sigma);
        out.convertTo(work_, CV_32F);
        work_ += noise_;
        work_.convertTo(out, CV_8U);
    }
    if (codec_) {
        out.copyTo(work_blur_);
        codec_->apply(work_blur_, out);
    } else if (drawn_.codec == "jpeg") {
        std::vector<uchar> bytes;
        cv::imencode(".jpg", out, bytes, {cv::IMWRITE_JPEG_QUALITY, drawn_.quantiser});
        out = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
        if (out.empty()) {
            throw std::runtime_error("JPEG round trip failed");
        }
    }
}

std::vector<cv::Point2f> FrameDegrader::map(const std::vector<cv::Point2f>& pts) const {
    std::vector<cv::Point2f> out;
    cv::transform(pts, out, cv::Mat(geometry_));
    return out;
}

}  // namespace tracker::test
