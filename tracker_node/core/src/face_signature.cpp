// SPDX-License-Identifier: MIT
#include "face_signature.hpp"

#include <opencv2/imgproc.hpp>

namespace tracker::detail {

namespace {
// A region with less gray-level spread than this (standard deviation) holds no face.
constexpr double kMinStddev = 2.0;
}  // namespace

bool FaceSignature::thumbnail(const cv::Mat& gray, const Placement& at, cv::Mat& out) const {
    const cv::Rect inside = at.bounds & cv::Rect(0, 0, gray.cols, gray.rows);
    if (inside.area() < at.bounds.area() * 3 / 4 || inside.width < 4 || inside.height < 4) {
        return false;
    }
    // Sampled at twice the thumbnail size and then area-averaged, so the sampling does not alias.
    cv::Matx23f half = at.to_image;
    for (int r = 0; r < 2; ++r) {
        half(r, 0) *= 0.5f;
        half(r, 1) *= 0.5f;
    }
    cv::warpAffine(gray, sampled_, half, cv::Size(2 * kWidth, 2 * kHeight),
                   cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
    cv::resize(sampled_, small_, cv::Size(kWidth, kHeight), 0, 0, cv::INTER_AREA);
    small_.convertTo(out, CV_32F);
    cv::Scalar mean;
    cv::Scalar stddev;
    cv::meanStdDev(out, mean, stddev);
    if (stddev[0] < kMinStddev) {
        return false;
    }
    out -= mean[0];
    out /= cv::norm(out);
    return true;
}

FaceSignature::FaceSignature(const cv::Mat& gray, const Placement& at) {
    if (!thumbnail(gray, at, thumb_)) {
        thumb_.release();
    }
}

float FaceSignature::similarity(const cv::Mat& gray, const Placement& at) const {
    if (thumb_.empty() || !thumbnail(gray, at, scratch_)) {
        return -1;
    }
    return static_cast<float>(thumb_.dot(scratch_));
}

}  // namespace tracker::detail
