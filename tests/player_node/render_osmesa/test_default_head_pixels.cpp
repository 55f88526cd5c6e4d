// SPDX-License-Identifier: MIT
// The default head deformed by FAPs and rendered: framing, jaw/lips opening, lids closing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "fap/fap_frame.hpp"
#include "player/deformer.hpp"
#include "player/head_model.hpp"
#include "player/offscreen_renderer.hpp"
#include "render_test_util.hpp"

namespace {

struct Env {
    Env() { setenv("MESA_SHADER_CACHE_DISABLE", "true", 1); }
};
const Env kEnv;

class RenderHead : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        head_ = new player::FaceMesh(player::make_default_head());
        deformer_ = new player::Deformer(*head_);
    }
    static void TearDownTestSuite() {
        delete deformer_;
        delete head_;
    }

    cv::Mat render(player::OffscreenRenderer& r, const fap::FapFrame& frame) const {
        std::vector<float> pos(head_->positions.size()), nrm(head_->positions.size());
        deformer_->apply(frame, pos, nrm);
        r.draw(pos, nrm);
        cv::Mat bgr;
        r.read_bgr(bgr);
        return bgr;
    }
    /// Pixel box around feature points `a`..`b` of the neutral head, grown by `pad` pixels.
    cv::Rect box_around(const player::OffscreenRenderer& r, std::initializer_list<const char*> ids,
                        int pad) const {
        cv::Rect box;
        bool first = true;
        for (const char* id : ids) {
            const auto p = head_->feature_points().at(fap::fp(id));
            const auto px = r.project(
                    {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
            const cv::Rect one(static_cast<int>(px[0]) - pad, static_cast<int>(px[1]) - pad,
                               2 * pad + 1, 2 * pad + 1);
            box = first ? one : (box | one);
            first = false;
        }
        return box & cv::Rect(0, 0, r.width(), r.height());
    }

    static player::FaceMesh* head_;
    static player::Deformer* deformer_;
};
player::FaceMesh* RenderHead::head_ = nullptr;
player::Deformer* RenderHead::deformer_ = nullptr;

TEST_F(RenderHead, neutral_face_is_centred_and_skin_coloured) {
    player::OffscreenRenderer r(160, 120);
    r.set_mesh(*head_);
    const cv::Mat img = render(r, fap::FapFrame{});
    const auto s = render_test::skin_stats(img);
    ASSERT_GT(s.count, 160 * 120 / 10);
    EXPECT_NEAR(s.centroid.x, 80, 10);
    EXPECT_NEAR(s.centroid.y, 60, 14);
    // The subject's left pupil (+x) appears on the image's right, level with the right pupil.
    const cv::Rect left = box_around(r, {"3.5"}, 0), right = box_around(r, {"3.6"}, 0);
    EXPECT_GT(left.x, 80);
    EXPECT_LT(right.x, 80);
    EXPECT_NEAR(left.y, right.y, 1);
}

// A head turned 15-30° looks through the inner corner of an eye slit, 24 mm in front of the
// eyeball's centre, past the eyeball into the head: the eye sockets' back must be there, not the
// background.
TEST_F(RenderHead, a_turned_head_shows_no_background_through_the_eye_corners) {
    player::OffscreenRenderer r(640, 480);
    r.set_mesh(*head_);
    for (const int yaw_deg : {-30, -20, 20, 30}) {
        fap::FapFrame f;
        f.set(49, yaw_deg * 1745);
        std::vector<float> pos(head_->positions.size()), nrm(head_->positions.size());
        deformer_->apply(f, pos, nrm);
        r.draw(pos, nrm);
        cv::Mat img;
        r.read_bgr(img);
        const cv::Vec3b background = img.at<cv::Vec3b>(0, 0);
        const auto is_background = [&background](const cv::Vec3b& c) {
            return std::abs(c[0] - background[0]) + std::abs(c[1] - background[1]) +
                           std::abs(c[2] - background[2]) <
                   12;
        };
        // The nearer eye's inner corner: the left eye's (3.11) when the head turns to its right.
        const char* corner = yaw_deg < 0 ? "3.11" : "3.12";
        const auto v = static_cast<std::size_t>(head_->vertex_of(fap::fp(corner)));
        const auto px = r.project({pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]});
        const cv::Rect box =
                cv::Rect(static_cast<int>(px[0]) - 10, static_cast<int>(px[1]) - 8, 21, 17) &
                cv::Rect(0, 0, img.cols, img.rows);
        int seen = 0;
        for (int y = box.y; y < box.br().y; ++y) {
            for (int x = box.x; x < box.br().x; ++x) {
                seen += is_background(img.at<cv::Vec3b>(y, x)) ? 1 : 0;
            }
        }
        EXPECT_EQ(seen, 0) << "yaw " << yaw_deg << "°, corner " << corner;
    }
}

TEST_F(RenderHead, opening_the_jaw_darkens_the_mouth) {
    player::OffscreenRenderer r(160, 120);
    r.set_mesh(*head_);
    // Between the inner lips' mid-points (2.6-2.9): the corners keep their height while the jaw
    // drops, so the mouth opens in its middle.
    const cv::Rect mouth = box_around(r, {"2.2", "2.3", "2.6", "2.7", "2.8", "2.9"}, 2);
    ASSERT_GT(mouth.area(), 10);
    const double closed = render_test::mean_luma(render(r, fap::FapFrame{})(mouth));
    fap::FapFrame open;
    open.set(3, 400);   // open_jaw
    open.set(4, -150);  // lower_t_midlip < 0: the upper inner lip goes up
    open.set(5, -300);  // raise_b_midlip < 0: the lower inner lip goes down
    const double opened = render_test::mean_luma(render(r, open)(mouth));
    EXPECT_LT(opened, closed - 20) << "closed " << closed << " open " << opened;
}

// Open teeth read as teeth, not a flat white slab: along a row through the upper incisors
// (between their biting edge and the upper lip), the gaps between teeth are darker than the teeth
// either side of them (the old tube's shallow grooves left one 210-232 band with at most one dip).
TEST_F(RenderHead, open_teeth_show_gaps_between_teeth) {
    player::OffscreenRenderer r(640, 480, 4);
    r.set_mesh(*head_);
    fap::FapFrame open;
    open.set(3, 500);   // open_jaw
    open.set(4, -300);  // the upper inner lip up, baring the upper teeth
    open.set(5, -300);
    const cv::Mat img = render(r, open);
    const auto at = [&](const char* id) {
        const auto p = head_->feature_points().at(fap::fp(id));
        return r.project(
                {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
    };
    // 9.10: the upper incisors' biting edge, at the middle of the left central incisor (half its
    // width from the midline). The row 2 px above it, across both central incisors and the
    // near halves of the laterals: the midline and the two boundaries of the central incisors.
    const auto edge = at("9.10");
    const int row = static_cast<int>(std::lround(edge[1])) - 2;
    const int half = static_cast<int>(std::lround(2.4 * std::abs(edge[0] - 320.f)));
    cv::Mat gray;
    cv::cvtColor(img(cv::Rect(320 - half, row, 2 * half + 1, 1)), gray, cv::COLOR_BGR2GRAY);
    std::vector<int> luma(gray.begin<std::uint8_t>(), gray.end<std::uint8_t>());
    // A gap: a local minimum 30+ grey levels darker than the brightest within 4 px on each side.
    int gaps = 0;
    for (std::size_t i = 1; i + 1 < luma.size(); ++i) {
        const auto lo = static_cast<long>(i >= 4 ? i - 4 : 0);
        const auto hi = static_cast<long>(std::min(luma.size(), i + 5));
        const int left = *std::max_element(luma.begin() + lo, luma.begin() + static_cast<long>(i));
        const int right =
                *std::max_element(luma.begin() + static_cast<long>(i) + 1, luma.begin() + hi);
        const bool minimum = luma[i] <= luma[i - 1] && luma[i] <= luma[i + 1];
        gaps += minimum && luma[i] + 30 < left && luma[i] + 30 < right ? 1 : 0;
    }
    EXPECT_GE(gaps, 3) << "the upper teeth are one band along row " << row << ": "
                       << cv::format(gray, cv::Formatter::FMT_NUMPY);
}

// Mouth width in the picture: the lips' horizontal extent (lip-coloured pixels in a band around
// the mouth) changes as the outer lip corners' feature points do, whose displacement is the
// stretch FAPs' value x MW0 (test_player_deform), when the inner and outer corners get the same
// value, as the tracker sends them. Measured at 640x480: +18, +36, +54, -17 px for +17.7, +35.4,
// +53.1, -17.7 px of the feature points. (Only 53/54, the inner corners left at 0, widen the
// picture by half of that: the lips' outline runs between the two corners.) The tolerance is
// 10 % and 2 px: the lips' extent is read to the pixel, and their shading at the very corner is
// not the feature point's.
TEST_F(RenderHead, mouth_width_in_the_picture_follows_the_stretch_faps) {
    player::OffscreenRenderer r(640, 480);
    r.set_mesh(*head_);
    const cv::Rect band = box_around(r, {"8.1", "8.2", "8.3", "8.4"}, 60);
    const auto is_lip = [](const cv::Vec3b& c) {
        return c[2] > 60 && c[1] < 0.62 * c[2] && c[0] < 0.62 * c[2];
    };
    const auto lip_width = [&](const cv::Mat& img) {
        int lo = img.cols, hi = -1;
        for (int y = band.y; y < band.br().y; ++y) {
            for (int x = band.x; x < band.br().x; ++x) {
                if (is_lip(img.at<cv::Vec3b>(y, x))) {
                    lo = std::min(lo, x);
                    hi = std::max(hi, x);
                }
            }
        }
        return hi - lo;
    };
    const auto corners_px = [&](const fap::FapFrame& f) {
        const auto s = deformer_->deformed_feature_points(f);
        const auto at = [&](const char* id) {
            const auto p = s.at(fap::fp(id));
            return r.project(
                    {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
        };
        return static_cast<double>(at("8.3")[0] - at("8.4")[0]);
    };
    const int neutral = lip_width(render(r, fap::FapFrame{}));
    const double neutral_fp = corners_px(fap::FapFrame{});
    ASSERT_GT(neutral, 40);
    for (const int v : {-100, 100, 200, 300}) {
        fap::FapFrame f;
        for (const int n : {6, 7, 53, 54}) {
            f.set(n, v);
        }
        const double picture = lip_width(render(r, f)) - neutral;
        const double points = corners_px(f) - neutral_fp;
        EXPECT_NEAR(picture, points, 2.0 + 0.1 * std::abs(points)) << "stretch " << v;
    }
}

TEST_F(RenderHead, closed_lids_hide_the_eyes) {
    player::OffscreenRenderer r(320, 240);
    r.set_mesh(*head_);
    const cv::Rect eyes = box_around(r, {"3.7", "3.12", "3.1", "3.2", "3.3", "3.4"}, 3);
    const int open_white = render_test::count_eye_white(render(r, fap::FapFrame{})(eyes));
    EXPECT_GT(open_white, 10);
    fap::FapFrame closed;
    for (int f : {19, 20}) {
        closed.set(f, 1000);  // close_t_*_eyelid: together with close_b the lids meet
    }
    for (int f : {21, 22}) {
        closed.set(f, 200);
    }
    const int closed_white = render_test::count_eye_white(render(r, closed)(eyes));
    EXPECT_LT(closed_white, std::max(2, open_white / 10))
            << "open " << open_white << " closed " << closed_white;
}

}  // namespace
