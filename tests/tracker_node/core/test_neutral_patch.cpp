// SPDX-License-Identifier: MIT
// NeutralPatch (tracker_node/core/src/head/neutral_patch.*): a patch of the neutral frame found on
// a turned and scaled copy of it at its point with a near-perfect score, where the upright patch
// matches poorly; level and at the neutral size it is the neutral patch itself, never changed. And
// match_template_near's distance cost: a match near the prediction kept over a slightly stronger
// one at the search's edge, the far one still found when nothing near matches or when it lies
// near the second expected place.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "head/neutral_patch.hpp"
#include "tracker/stages.hpp"

namespace {

using tracker::detail::NeutralPatch;
constexpr double kDeg = std::numbers::pi / 180.0;

// A smooth random texture drawn out sideways, like the lids' and the nostrils' lines.
cv::Mat textured(cv::Size size) {
    cv::Mat noise(size, CV_32F);
    cv::RNG rng(7);
    rng.fill(noise, cv::RNG::NORMAL, 0, 1);
    cv::GaussianBlur(noise, noise, cv::Size(), 6.0, 1.5);
    cv::Mat out;
    cv::normalize(noise, out, 20, 235, cv::NORM_MINMAX, CV_8U);
    return out;
}

// The neutral image as a face rolled by `roll` (clockwise on screen positive, the head frame's
// sign) and scaled by `scale` about `pivot` shows it: OpenCV's angle is counter-clockwise.
cv::Mat turned(const cv::Mat& neutral, cv::Point2f pivot, double roll, double scale) {
    const cv::Mat m = cv::getRotationMatrix2D(pivot, -roll / kDeg, scale);
    cv::Mat out;
    cv::warpAffine(neutral, out, m, neutral.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    return out;
}

struct Found {
    cv::Point2f point;
    float score;
};

Found find(const cv::Mat& frame, const cv::Mat& templ, cv::Point2f offset, cv::Point2f guess) {
    cv::Mat buf;
    const tracker::TemplateMatch m =
            tracker::match_template_near(frame, templ, guess - offset, 8, buf);
    return {m.top_left + offset, m.score};
}

TEST(NeutralPatch,
     finds_its_point_on_a_rolled_and_scaled_face_that_the_upright_patch_matches_poorly) {
    const cv::Mat neutral = textured({200, 160});
    const cv::Point2f pivot(100, 80);      // the head frame's anchor
    const cv::Point2f point(130, 95);      // the patch's point, off the pivot like an eye corner
    const cv::Rect rect(116, 87, 29, 15);  // wide and low, not centred on the point
    for (const double roll_deg : {-15.0, 12.0}) {
        const double roll = roll_deg * kDeg;
        const double scale = 0.9;
        const cv::Mat frame = turned(neutral, pivot, roll, scale);
        const cv::Point2f d = point - pivot;
        const cv::Point2f truth =
                pivot +
                static_cast<float>(scale) *
                        cv::Point2f(
                                static_cast<float>(std::cos(roll) * d.x - std::sin(roll) * d.y),
                                static_cast<float>(std::sin(roll) * d.x + std::cos(roll) * d.y));
        NeutralPatch patch(neutral, rect, point);
        const Found upright = find(frame, patch.neutral(), patch.neutral_offset(), truth);
        const cv::Mat& templ = patch.at(static_cast<float>(scale), static_cast<float>(roll));
        const Found turned_patch = find(frame, templ, patch.offset(), truth);
        SCOPED_TRACE(roll_deg);
        EXPECT_LT(cv::norm(turned_patch.point - truth), 0.6);
        EXPECT_GT(turned_patch.score, 0.97f);
        EXPECT_LT(upright.score, turned_patch.score - 0.2f);  // what the upright patch matched
    }
}

TEST(NeutralPatch, is_the_neutral_patch_within_a_degree_and_three_percent) {
    const cv::Mat neutral = textured({120, 100});
    NeutralPatch patch(neutral, cv::Rect(40, 30, 21, 17), {50, 38});
    const cv::Mat& near_level = patch.at(1.02f, static_cast<float>(0.8 * kDeg));
    EXPECT_EQ(near_level.data, patch.neutral().data);
    EXPECT_EQ(patch.offset(), cv::Point2f(10, 8));
    // Turned once, it stays turned until the roll moves by over a degree again.
    const cv::Mat turned_once = patch.at(1.0f, static_cast<float>(5 * kDeg)).clone();
    EXPECT_NE(patch.at(1.0f, static_cast<float>(5 * kDeg)).data, patch.neutral().data);
    EXPECT_EQ(cv::norm(patch.at(1.0f, static_cast<float>(5.9 * kDeg)), turned_once, cv::NORM_INF),
              0.0);
    EXPECT_EQ(patch.at(1.0f, 0.0f).data, patch.neutral().data);
    // Resampling never wrote into the neutral patch.
    EXPECT_EQ(cv::norm(patch.neutral(), neutral(cv::Rect(40, 30, 21, 17)), cv::NORM_INF), 0.0);
}

TEST(TemplateMatch, a_distance_cost_keeps_the_match_near_the_prediction_over_a_stronger_far_one) {
    const cv::Mat texture = textured({60, 40});
    const cv::Mat templ = texture(cv::Rect(20, 12, 17, 11)).clone();
    // The template twice on a flat frame: blurred (a weaker match) 1 px from the prediction,
    // itself 8 px below it, as a squint's crease shows beside an eye corner.
    cv::Mat frame(120, 120, CV_8U, cv::Scalar(128));
    const cv::Point2f predicted(50, 40);
    cv::Mat weak;
    cv::GaussianBlur(templ, weak, cv::Size(), 1.2);
    weak.copyTo(frame(cv::Rect(51, 40, templ.cols, templ.rows)));
    templ.copyTo(frame(cv::Rect(50, 48, templ.cols, templ.rows)));
    cv::Mat buf;
    const tracker::TemplateMatch plain =
            tracker::match_template_near(frame, templ, predicted, 9, buf);
    const tracker::TemplateMatch costed = tracker::match_template_near(
            frame, templ, predicted, 9, buf, {predicted, 0.5f, std::nullopt});
    EXPECT_LT(cv::norm(plain.top_left - cv::Point2f(50, 48)), 0.5);
    EXPECT_GT(plain.score, 0.99f);
    ASSERT_LT(cv::norm(costed.top_left - cv::Point2f(51, 40)), 0.5);
    EXPECT_LT(costed.score, plain.score);  // the correlation itself, not less the cost
    EXPECT_GT(costed.score, 0.7f);
    // With nothing near the prediction the far match is still found.
    cv::Mat only_far(120, 120, CV_8U, cv::Scalar(128));
    templ.copyTo(only_far(cv::Rect(50, 48, templ.cols, templ.rows)));
    const tracker::TemplateMatch far = tracker::match_template_near(
            only_far, templ, predicted, 9, buf, {predicted, 0.5f, std::nullopt});
    EXPECT_LT(cv::norm(far.top_left - cv::Point2f(50, 48)), 0.5);
    EXPECT_GT(far.score, 0.99f);
    // A second expected place (the patch's own last match) makes the far match as cheap.
    const tracker::TemplateMatch near_second = tracker::match_template_near(
            frame, templ, predicted, 9, buf, {predicted, 0.5f, cv::Point2f(50, 47)});
    EXPECT_LT(cv::norm(near_second.top_left - cv::Point2f(50, 48)), 0.5);
}

}  // namespace
