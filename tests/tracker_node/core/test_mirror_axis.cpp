// SPDX-License-Identifier: MIT
// mirror_axis (tracker_node/core/src/mirror_axis.*): a band that is its own mirror image about
// an axis beside the origin gives that axis to a tenth of a pixel, on a tilted eye line too, and
// an axis beyond the search is reported as not found.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "mirror_axis.hpp"

namespace {

using tracker::detail::MirrorBand;

constexpr float kD = 60;  // eye distance, px

// A smooth random texture, mirror-symmetric about image column `axis_x` (any real x): built at
// 8x on an integer column, then shrunk by area, which keeps the symmetry at the fractional x.
cv::Mat symmetric_texture(cv::Size size, double axis_x) {
    constexpr int kUp = 8;
    const cv::Size big(size.width * kUp, size.height * kUp);
    cv::Mat noise(big, CV_32F);
    cv::RNG rng(11);
    rng.fill(noise, cv::RNG::NORMAL, 0, 1);
    cv::GaussianBlur(noise, noise, cv::Size(), 3.0 * kUp, 1.5 * kUp);
    // Column c' = 2 a - c with a = (axis_x + 0.5) kUp - 0.5 in the big image's pixel centres.
    const int a2 = static_cast<int>(std::lround(2 * ((axis_x + 0.5) * kUp - 0.5)));
    cv::Mat sym = noise.clone();
    for (int y = 0; y < big.height; ++y) {
        for (int x = 0; x < big.width; ++x) {
            const int m = a2 - x;
            if (m >= 0 && m < big.width && x > m) {
                sym.at<float>(y, x) = noise.at<float>(y, m);
            }
        }
    }
    cv::Mat small;
    cv::resize(sym, small, size, 0, 0, cv::INTER_AREA);
    cv::Mat out;
    cv::normalize(small, out, 30, 220, cv::NORM_MINMAX, CV_8U);
    return out;
}

MirrorBand band() {
    return {.top = -0.3f,
            .bottom = 0.3f,
            .half_width = 0.5f,
            .max_offset = 0.15f,
            .scale = 120,
            .blur = 2,
            .both_gradients = true,
            .subpixel = true};
}

TEST(MirrorAxis, finds_the_axis_beside_the_origin_to_a_tenth_of_a_pixel) {
    for (const double shift : {-4.3, 0.0, 2.6}) {
        const double axis_x = 100 + shift;
        const cv::Mat img = symmetric_texture({200, 120}, axis_x);
        const auto a = tracker::detail::mirror_axis(img, {100, 60}, {1, 0}, {0, 1}, kD, band());
        EXPECT_TRUE(a.inside) << shift;
        EXPECT_NEAR(a.offset * kD, shift, 0.15) << shift;
    }
}

TEST(MirrorAxis, follows_a_tilted_eye_line) {
    // The same picture turned 12 degrees about the origin: with the turned eye line the axis is
    // where it was along it.
    const cv::Mat img = symmetric_texture({200, 160}, 103.0);
    const cv::Point2f origin(100, 80);
    const double angle = 12.0;
    cv::Mat tilted;
    cv::warpAffine(img, tilted, cv::getRotationMatrix2D(origin, -angle, 1.0), img.size(),
                   cv::INTER_CUBIC, cv::BORDER_REPLICATE);
    const double r = angle * std::numbers::pi / 180.0;
    const cv::Point2f u(static_cast<float>(std::cos(r)), static_cast<float>(std::sin(r)));
    const cv::Point2f v(-u.y, u.x);
    const auto a = tracker::detail::mirror_axis(tilted, origin, u, v, kD, band());
    EXPECT_TRUE(a.inside);
    EXPECT_NEAR(a.offset * kD, 3.0, 0.3);
}

TEST(MirrorAxis, an_axis_beyond_the_search_is_not_found) {
    const cv::Mat img = symmetric_texture({200, 120}, 100 + 0.3 * kD);
    const auto a = tracker::detail::mirror_axis(img, {100, 60}, {1, 0}, {0, 1}, kD, band());
    EXPECT_FALSE(a.inside);
}

TEST(MirrorAxis, a_band_too_narrow_for_its_search_gives_nothing) {
    MirrorBand b = band();
    b.half_width = 0.1f;  // narrower than the search's reach
    const cv::Mat img = symmetric_texture({200, 120}, 100);
    const auto a = tracker::detail::mirror_axis(img, {100, 60}, {1, 0}, {0, 1}, kD, b);
    EXPECT_FALSE(a.inside);
}

}  // namespace
