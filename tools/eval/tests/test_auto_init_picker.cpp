// SPDX-License-Identifier: MIT
// tracker::AutoInitPicker on franck's first frames through the H.264 family's encoder: a
// constant-rate encoder starves its first I-frame, auto_init on that smear takes a brow or an
// eye corner for a pupil, and the picker starts on a later frame whose pupils are the pupils.
// A sharp start is kept: frame 0, with auto_init's own boxes.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "condition_families.hpp"
#include "degraded_video.hpp"
#include "franck_gt.hpp"
#include "tracker/init_boxes.hpp"

namespace {

cv::Point2f centre(const cv::Rect& r) {
    return {static_cast<float>(r.x) + 0.5f * static_cast<float>(r.width),
            static_cast<float>(r.y) + 0.5f * static_cast<float>(r.height)};
}

struct Start {
    cv::Mat frame0;  // the degraded frame 0
    int frame = -1;  // the picker's choice
    std::optional<tracker::InitBoxes> boxes;
};

// The picker over the first frames of franck degraded by `d` (the frames as eval_robustness
// degrades them, one degrader, in order).
Start pick(const tracker::test::Degradation& d, const std::vector<cv::Mat>& bgr) {
    tracker::test::FrameDegrader degrader(d, bgr.front().size(), {200, 160});
    tracker::AutoInitPicker picker;
    Start s;
    cv::Mat g;
    for (const cv::Mat& f : bgr) {
        degrader.apply_bgr(f, g);
        if (s.frame0.empty()) {
            s.frame0 = g.clone();
        }
        if (picker.offer(g)) {
            break;
        }
    }
    picker.finish();
    s.frame = picker.frame();
    s.boxes = picker.boxes();
    return s;
}

class AutoInitPickerFranck : public ::testing::Test {
protected:
    void SetUp() override {
        gt_ = tracker::test::load_franck_gt(std::string(FAP_SHARED_DATA) +
                                            "/talking_face_gt/franck_gt68_webm360.txt");
        cv::VideoCapture cap(std::string(FAP_SHARED_DATA) + "/video/franck.webm");
        cv::Mat f;
        while (cap.isOpened() && static_cast<int>(bgr_.size()) < tracker::AutoInitPicker::kWindow &&
               cap.read(f)) {
            bgr_.push_back(f.clone());
        }
        if (gt_.empty() || static_cast<int>(bgr_.size()) < tracker::AutoInitPicker::kWindow) {
            GTEST_SKIP() << "franck data not found under " << FAP_SHARED_DATA;
        }
    }
    // The larger of the two pupils' distances from the GT of `frame`, in IODs.
    [[nodiscard]] double pupil_error(const tracker::InitBoxes& b, int frame) const {
        const auto& g = gt_[static_cast<std::size_t>(frame)];
        const double iod = cv::norm(g[31] - g[36]);
        return std::max(cv::norm(centre(b.left_pupil) - g[36]),
                        cv::norm(centre(b.right_pupil) - g[31])) /
               iod;
    }
    std::vector<std::vector<cv::Point2f>> gt_;
    std::vector<cv::Mat> bgr_;
};

TEST_F(AutoInitPickerFranck, passes_over_a_starved_first_i_frame) {
    // h264.1 (85 kbit/s) and h264.3 (38 kbit/s) of seed 7: eval_robustness --init auto tracked
    // beside the face from frame 0 (pupils 0.23-0.25 IOD on 2500-4997).
    for (const int draw : {1, 3}) {
        const auto d = tracker::test::draw_condition("h264", 7, draw);
        const Start s = pick(d, bgr_);
        const auto at0 = tracker::auto_init(s.frame0);
        ASSERT_TRUE(at0.has_value()) << d.name;
        EXPECT_GT(pupil_error(*at0, 0), 0.2) << d.name << ": frame 0 is no longer a smear";
        ASSERT_TRUE(s.boxes.has_value()) << d.name;
        EXPECT_GT(s.frame, 0) << d.name;
        EXPECT_LT(s.frame, 20) << d.name;
        EXPECT_LT(pupil_error(*s.boxes, s.frame), 0.1) << d.name << " frame " << s.frame;
    }
}

TEST_F(AutoInitPickerFranck, keeps_a_sharp_frame_0_and_its_boxes) {
    // The clean clip, a constant-qp draw and a blurred one: frame 0, auto_init's boxes on it.
    std::vector<tracker::test::Degradation> ds;
    for (const auto& d : tracker::test::degradations()) {
        if (d.name == "clean") {
            ds.push_back(d);
        }
    }
    ds.push_back(tracker::test::draw_condition("h264", 7, 2));     // qp 31
    ds.push_back(tracker::test::draw_condition("defocus", 7, 2));  // r 3.5 px
    ASSERT_EQ(ds.size(), 3U);
    for (const auto& d : ds) {
        const Start s = pick(d, bgr_);
        ASSERT_TRUE(s.boxes.has_value()) << d.name;
        EXPECT_EQ(s.frame, 0) << d.name;
        const auto at0 = tracker::auto_init(s.frame0);
        ASSERT_TRUE(at0.has_value()) << d.name;
        EXPECT_EQ(s.boxes->left_pupil, at0->left_pupil) << d.name;
        EXPECT_EQ(s.boxes->right_pupil, at0->right_pupil) << d.name;
        EXPECT_EQ(s.boxes->mouth, at0->mouth) << d.name;
    }
}

}  // namespace

namespace {

// cap13 through a constant qp of 45 (h264.0 of seed 7): the encoder sends frames 8-49 as one
// repeated picture, whose constellation is 8 px (0.19 of the eye distance) off; repeated, it
// confirmed itself and the picker chose it. A repeat now neither confirms nor breaks a run, and
// the start stays on frame 0, whose boxes are the clean clip's.
TEST(AutoInitPickerCap13, a_repeated_picture_does_not_confirm_itself) {
    cv::VideoCapture cap(std::string(FAP_SHARED_DATA) + "/video/cap13_edit2.mp4");
    std::vector<cv::Mat> bgr;
    cv::Mat f;
    while (cap.isOpened() && static_cast<int>(bgr.size()) < tracker::AutoInitPicker::kWindow &&
           cap.read(f)) {
        bgr.push_back(f.clone());
    }
    if (static_cast<int>(bgr.size()) < tracker::AutoInitPicker::kWindow) {
        GTEST_SKIP() << "cap13_edit2.mp4 not found under " << FAP_SHARED_DATA;
    }
    cv::Mat gray0;
    cv::cvtColor(bgr.front(), gray0, cv::COLOR_BGR2GRAY);
    const auto clean = tracker::auto_init(gray0);
    ASSERT_TRUE(clean.has_value());
    const Start s = pick(tracker::test::draw_condition("h264", 7, 0), bgr);
    ASSERT_TRUE(s.boxes.has_value());
    const double d = cv::norm(centre(clean->left_pupil) - centre(clean->right_pupil));
    EXPECT_LT(cv::norm(centre(s.boxes->left_pupil) - centre(clean->left_pupil)), 0.1 * d)
            << "frame " << s.frame;
    EXPECT_LT(cv::norm(centre(s.boxes->right_pupil) - centre(clean->right_pupil)), 0.1 * d)
            << "frame " << s.frame;
}

}  // namespace
