// SPDX-License-Identifier: MIT
// The degradations of eval_robustness: GT points move with the pixels, and every run gives the
// same frames.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "degraded_video.hpp"

namespace {

using tracker::test::Degradation;
using tracker::test::degradations;
using tracker::test::FrameDegrader;

const cv::Size kSize(360, 288);
const cv::Point2f kFaceCentre(170, 150);

const Degradation& named(const std::string& name) {
    for (const Degradation& d : degradations()) {
        if (d.name == name) {
            return d;
        }
    }
    throw std::invalid_argument("no degradation " + name);
}

/// Fine random texture moving 2 px per frame: detail the codec must spend bits on.
cv::Mat test_frame(int i) {
    static const cv::Mat texture = [] {
        cv::Mat t(kSize.height, kSize.width + 200, CV_8UC1);
        cv::RNG rng(7);
        rng.fill(t, cv::RNG::UNIFORM, 0, 256);
        cv::GaussianBlur(t, t, {3, 3}, 0.8);
        return t;
    }();
    return texture(cv::Rect(2 * i, 0, kSize.width, kSize.height)).clone();
}

TEST(DegradedVideo, geometric_conditions_map_points_as_they_move_pixels) {
    const std::vector<cv::Point2f> spots{{100, 80}, {260, 200}, {170, 150}};
    for (const char* name : {"large", "near", "small", "roll8", "clean"}) {
        for (const cv::Point2f& spot : spots) {
            FrameDegrader d(named(name), kSize, kFaceCentre);
            cv::Mat f = cv::Mat::zeros(kSize, CV_8UC1);
            cv::circle(f, cv::Point(static_cast<int>(spot.x), static_cast<int>(spot.y)), 4, 255,
                       -1);
            cv::GaussianBlur(f, f, {9, 9}, 2);
            cv::Mat out;
            d.apply(f, out);
            ASSERT_EQ(out.size(), d.size()) << name;
            const cv::Moments m = cv::moments(out);
            const cv::Point2f seen(static_cast<float>(m.m10 / m.m00),
                                   static_cast<float>(m.m01 / m.m00));
            const cv::Point2f expected = d.map({spot})[0];
            EXPECT_LT(cv::norm(seen - expected), 0.1)
                    << name << " spot " << spot << " seen " << seen << " mapped " << expected;
        }
    }
    EXPECT_EQ(FrameDegrader(named("large"), kSize, kFaceCentre).size(), cv::Size(720, 576));
    EXPECT_EQ(FrameDegrader(named("near"), kSize, kFaceCentre).size(), cv::Size(468, 374));
    EXPECT_EQ(FrameDegrader(named("small"), kSize, kFaceCentre).size(), cv::Size(240, 192));
}

TEST(DegradedVideo, every_condition_is_deterministic_and_degrades) {
    for (const Degradation& c : degradations()) {
        FrameDegrader a(c, kSize, kFaceCentre), b(c, kSize, kFaceCentre);
        double psnr = 0;
        for (int i = 0; i < 30; ++i) {
            const cv::Mat f = test_frame(i);
            cv::Mat oa, ob;
            a.apply(f, oa);
            b.apply(f, ob);
            ASSERT_EQ(oa.type(), CV_8UC1) << c.name;
            ASSERT_EQ(cv::norm(oa, ob, cv::NORM_INF), 0) << c.name << " frame " << i;
            if (oa.size() == f.size()) {
                psnr = cv::PSNR(oa, f);
            }
        }
        if (c.name == "clean" || c.name == "absence") {
            EXPECT_GT(psnr, 99) << c.name;  // OpenCV's PSNR of identical images is 361
        } else if (c.name == "dim" || c.name == "compressed" || c.name == "noise") {
            EXPECT_LT(psnr, 35) << c.name;  // visibly degraded
            EXPECT_GT(psnr, 5) << c.name;   // but still the picture
        }
    }
}

}  // namespace
