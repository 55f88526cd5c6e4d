// SPDX-License-Identifier: MIT
// The degradations of eval_robustness: GT points move with the pixels, and every run gives the
// same frames.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <set>
#include <string>

#include "condition_families.hpp"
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

using tracker::test::condition_families;
using tracker::test::draw_condition;

TEST(ConditionFamilies, draws_are_reproducible_distinct_and_in_range) {
    for (const auto& f : condition_families()) {
        std::set<std::string> settings;
        const int draws = f.distinct > 0 ? f.distinct : 8;
        for (int i = 0; i < draws; ++i) {
            const Degradation a = draw_condition(f.name, 7, i);
            const Degradation b = draw_condition(f.name, 7, i);
            EXPECT_EQ(a.what, b.what) << f.name;
            EXPECT_EQ(a.name, f.name + "." + std::to_string(i));
            EXPECT_EQ(a.family, f.name);
            settings.insert(a.what);
            const auto& d = a.drawn;
            EXPECT_GE(d.gamma, 0.5) << a.what;
            EXPECT_LE(d.gamma, 2.2) << a.what;
            EXPECT_GE(d.exposure_gain, 0.45) << a.what;
            EXPECT_LE(d.exposure_gain, 2.0) << a.what;
            EXPECT_GE(d.exposure_offset, -75) << a.what;
            EXPECT_LE(d.exposure_offset, 40) << a.what;
            EXPECT_LE(d.defocus_px, 3.5) << a.what;
            EXPECT_LE(d.noise_sigma, 16) << a.what;
            if (f.name == "h264") {
                EXPECT_TRUE((d.bit_rate >= 32'000 && d.bit_rate <= 200'000) ||
                            (d.bit_rate == 0 && d.quantiser >= 30 && d.quantiser <= 46))
                        << a.what;
            }
            if (f.name == "pair") {
                EXPECT_NE(a.what.find(" + "), std::string::npos) << a.what;
            }
        }
        // The draws spread over the range: all distinct but for a whole-number setting drawn
        // twice (a JPEG quality, a qp); a family of two phases gives both, whatever the seed.
        EXPECT_GE(static_cast<int>(settings.size()), f.distinct > 0 ? draws : draws - 2) << f.name;
        if (f.distinct == 0) {
            EXPECT_NE(draw_condition(f.name, 8, 0).what + draw_condition(f.name, 8, 1).what,
                      draw_condition(f.name, 7, 0).what + draw_condition(f.name, 7, 1).what)
                    << f.name;
        }
    }
    EXPECT_THROW((void)draw_condition("fog", 1, 0), std::invalid_argument);
}

TEST(ConditionFamilies, every_draw_is_deterministic_and_degrades) {
    cv::Mat bgr;
    for (const auto& f : condition_families()) {
        for (int i = 0; i < 2; ++i) {
            const Degradation c = draw_condition(f.name, 3, i);
            FrameDegrader a(c, kSize, kFaceCentre), b(c, kSize, kFaceCentre);
            double psnr = 0;
            int fed = 0;
            for (int k = 0; k < 12; ++k) {
                if (!a.feeds(k)) {
                    continue;
                }
                ++fed;
                const cv::Mat g = test_frame(k);
                // A colour frame whose channels differ, so a colour cast changes the gray.
                cv::Mat ch[3] = {g, 255 - g, g / 2 + 64};
                cv::merge(ch, 3, bgr);
                cv::Mat gray, oa, ob;
                cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
                a.apply_bgr(bgr, oa);
                b.apply_bgr(bgr, ob);
                ASSERT_EQ(oa.type(), CV_8UC1) << c.what;
                ASSERT_EQ(oa.size(), kSize) << c.what;
                ASSERT_EQ(cv::norm(oa, ob, cv::NORM_INF), 0) << c.what << " frame " << k;
                psnr = cv::PSNR(oa, gray);
            }
            if (f.name == "half_rate") {
                EXPECT_EQ(fed, i == 0 ? 6 : 7) << c.what;  // frame 0 (the init) and one phase
                EXPECT_GT(psnr, 99) << c.what;
            } else {
                EXPECT_EQ(fed, c.drawn.frame_step > 1 ? (c.drawn.frame_phase == 0 ? 6 : 7) : 12)
                        << c.what;
                EXPECT_LT(psnr, 40) << c.what;  // visibly changed
                EXPECT_GT(psnr, 5) << c.what;   // but still the picture
            }
        }
    }
}

// The dark family is darker than a gain: its shadows are crushed to black.
TEST(ConditionFamilies, dark_crushes_the_shadows) {
    const Degradation c = draw_condition("dark", 1, 0);
    FrameDegrader d(c, kSize, kFaceCentre);
    cv::Mat ramp(kSize, CV_8UC1), out;
    for (int y = 0; y < ramp.rows; ++y) {
        ramp.row(y).setTo(y * 255 / (ramp.rows - 1));
    }
    d.apply(ramp, out);
    EXPECT_EQ(out.at<uchar>(static_cast<int>(0.08 * ramp.rows), 0), 0) << c.what;
    EXPECT_LT(out.at<uchar>(ramp.rows / 2, 0), 100) << c.what;
    EXPECT_GT(out.at<uchar>(ramp.rows - 1, 0), 150) << c.what;
}

}  // namespace
