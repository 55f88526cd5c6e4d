// SPDX-License-Identifier: MIT
// The head-pose reference on synthetic views of its own mean face (known angles, the signs of
// FAPs 48-50 as the picture shows them), its figures, and its bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "fap/error.hpp"
#include "pose_reference_core.hpp"
#include "temp_folder.hpp"

namespace {

using fap::eval::Angles;
using fap::eval::Camera;
using fap::eval::Landmarks;

const Camera kCamera = Camera::for_image(360, 288);

// A view of the mean face: the head's rotation since frame 0 is `pose` (face axes), frame 0's
// own rotation in the camera is `base` (camera axes), at depth 420 model units, shifted by `shift`.
Landmarks view(const Angles& pose, const cv::Matx33d& base, cv::Point3d shift = {0, 0, 0}) {
    const cv::Matx33d s(1, 0, 0, 0, -1, 0, 0, 0, -1);
    const cv::Matx33d r = s * fap::eval::face_rotation(pose) * s * base;
    Landmarks l(68, cv::Point2d(0, 0));
    for (const auto& p : fap::eval::rigid_points()) {
        const cv::Vec3d q = r * cv::Vec3d(p.model.x, p.model.y, p.model.z) +
                            cv::Vec3d(shift.x, shift.y, 420 + shift.z);
        l[static_cast<std::size_t>(p.fgnet)] = {kCamera.cx + kCamera.f * q[0] / q[2],
                                                kCamera.cy + kCamera.f * q[1] / q[2]};
    }
    return l;
}

// The same view with its points in iBUG-300W's slots (dlib's numbering), the others left at 0.
Landmarks as_ibug(const Landmarks& fgnet) {
    Landmarks l(68, cv::Point2d(0, 0));
    for (const auto& p : fap::eval::rigid_points()) {
        l[static_cast<std::size_t>(p.ibug)] = fgnet[static_cast<std::size_t>(p.fgnet)];
    }
    return l;
}

// franck's frame 0 is rolled about 9 degrees and turned a little: a base that is not identity.
cv::Matx33d base_rotation() {
    const cv::Matx33d s(1, 0, 0, 0, -1, 0, 0, 0, -1);
    return s * fap::eval::face_rotation({4, -6, -9}) * s;
}

TEST(PoseReference, angles_round_trip_through_the_rotation) {
    for (const Angles a : {Angles{12, -7, 5}, Angles{-30, 20, -15}, Angles{0, 0, 40}}) {
        const Angles b = fap::eval::angles_of(fap::eval::face_rotation(a));
        EXPECT_NEAR(b.yaw, a.yaw, 1e-9);
        EXPECT_NEAR(b.pitch, a.pitch, 1e-9);
        EXPECT_NEAR(b.roll, a.roll, 1e-9);
    }
}

TEST(PoseReference, recovers_known_angles_relative_to_frame_0) {
    const cv::Matx33d base = base_rotation();
    const std::vector<Angles> truth = {{0, 0, 0},  {12, -7, 5},   {-20, 10, -3},
                                       {0, 15, 0}, {-8, -12, 14}, {25, 0, 0}};
    std::vector<Landmarks> frames;
    for (std::size_t k = 0; k < truth.size(); ++k) {
        frames.push_back(view(truth[k], base, {3.0 * static_cast<double>(k), -2, 10}));
    }
    const auto poses = fap::eval::reference_poses(frames, kCamera);
    ASSERT_EQ(poses.size(), truth.size());
    for (std::size_t k = 0; k < truth.size(); ++k) {
        ASSERT_TRUE(poses[k].valid) << k;
        EXPECT_LT(poses[k].rms_px, 1e-4) << k;
        EXPECT_NEAR(poses[k].angles.yaw, truth[k].yaw, 1e-3) << k;
        EXPECT_NEAR(poses[k].angles.pitch, truth[k].pitch, 1e-3) << k;
        EXPECT_NEAR(poses[k].angles.roll, truth[k].roll, 1e-3) << k;
    }
}

TEST(PoseReference, camera_pose_is_the_heads_own_turn_against_the_camera) {
    // A head turned (4, -6, -9) from square to the camera, then by more: the turn against the
    // camera is the whole rotation, in either numbering; a frame off the mean face has none.
    const auto square = fap::eval::camera_pose(view({0, 0, 0}, base_rotation()), kCamera);
    ASSERT_TRUE(square);
    EXPECT_NEAR(square->yaw, 4, 1e-3);
    EXPECT_NEAR(square->pitch, -6, 1e-3);
    EXPECT_NEAR(square->roll, -9, 1e-3);
    const cv::Matx33d s(1, 0, 0, 0, -1, 0, 0, 0, -1);
    const cv::Matx33d whole = s * fap::eval::face_rotation({12, -7, 5}) * s * base_rotation();
    const Angles expected = fap::eval::angles_of(s * whole * s);
    const auto turned = fap::eval::camera_pose(as_ibug(view({12, -7, 5}, base_rotation())), kCamera,
                                               fap::eval::Numbering::ibug);
    ASSERT_TRUE(turned);
    EXPECT_NEAR(turned->yaw, expected.yaw, 1e-3);
    EXPECT_NEAR(turned->pitch, expected.pitch, 1e-3);
    EXPECT_NEAR(turned->roll, expected.roll, 1e-3);
    Landmarks off = view({0, 0, 0}, base_rotation());
    off[67].y += 40;  // the nose tip 40 px down: no rigid head explains it
    EXPECT_FALSE(fap::eval::camera_pose(off, kCamera));
}

TEST(PoseReference, reads_the_rigid_points_in_dlibs_numbering_too) {
    const cv::Matx33d base = base_rotation();
    const std::vector<Angles> truth = {{0, 0, 0}, {12, -7, 5}, {-20, 10, -3}};
    std::vector<Landmarks> frames;
    for (const Angles& a : truth) {
        frames.push_back(as_ibug(view(a, base)));
    }
    fap::eval::ReferenceOptions ibug;
    ibug.numbering = fap::eval::Numbering::ibug;
    const auto poses = fap::eval::reference_poses(frames, kCamera, ibug);
    for (std::size_t k = 0; k < truth.size(); ++k) {
        ASSERT_TRUE(poses[k].valid) << k;
        EXPECT_NEAR(poses[k].angles.yaw, truth[k].yaw, 1e-3) << k;
        EXPECT_NEAR(poses[k].angles.pitch, truth[k].pitch, 1e-3) << k;
        EXPECT_NEAR(poses[k].angles.roll, truth[k].roll, 1e-3) << k;
    }
    // Read as FG-NET, the same rows put the nose and the eye corners elsewhere: no pose.
    EXPECT_THROW((void)fap::eval::reference_poses(frames, kCamera), fap::InputError);
}

// The signs as the picture shows them (FAP 49 + the nose to image right, FAP 48 + the head
// down, FAP 50 + counter-clockwise on screen), independent of the composition the tool uses.
TEST(PoseReference, signs_are_those_of_faps_48_to_50_in_the_picture) {
    const cv::Matx33d base = base_rotation();
    const Landmarks f0 = view({}, base);
    constexpr std::size_t kNose = 67, kRightOuter = 27, kLeftOuter = 32;
    const auto eyes_mid = [](const Landmarks& l) { return 0.5 * (l[kRightOuter] + l[kLeftOuter]); };
    const auto nose_from_eyes = [&](const Landmarks& l) { return l[kNose] - eyes_mid(l); };
    const auto eye_line = [](const Landmarks& l) {
        const cv::Point2d d = l[kLeftOuter] - l[kRightOuter];
        return std::atan2(-d.y, d.x);  // counter-clockwise on screen is positive
    };
    // The nose moves to image right (further right of the eyes than in frame 0) when the head
    // turns to the subject's left; down (below the eyes) when it tilts down.
    const Landmarks yaw = view({10, 0, 0}, base);
    const Landmarks pitch = view({0, 10, 0}, base);
    const Landmarks roll = view({0, 0, 10}, base);
    // Image axes of frame 0's head (franck's eyes are not level): project onto its eye line.
    const double c = std::cos(eye_line(f0)), s = std::sin(eye_line(f0));
    const auto along_eyes = [&](cv::Point2d v) { return c * v.x - s * v.y; };
    const auto below_eyes = [&](cv::Point2d v) { return s * v.x + c * v.y; };
    ASSERT_GT(along_eyes(nose_from_eyes(yaw)), along_eyes(nose_from_eyes(f0)) + 3);
    ASSERT_GT(below_eyes(nose_from_eyes(pitch)), below_eyes(nose_from_eyes(f0)) + 3);
    ASSERT_GT(eye_line(roll), eye_line(f0) + 0.15);
    const auto poses = fap::eval::reference_poses({f0, yaw, pitch, roll}, kCamera);
    EXPECT_GT(poses[1].angles.yaw, 9.9);
    EXPECT_GT(poses[2].angles.pitch, 9.9);
    EXPECT_GT(poses[3].angles.roll, 9.9);
}

TEST(PoseReference, another_zero_frame_and_excluded_frames) {
    const cv::Matx33d base = base_rotation();
    const std::vector<Landmarks> frames = {view({5, 0, 0}, base), view({0, 0, 0}, base),
                                           view({0, 8, 0}, base)};
    fap::eval::ReferenceOptions opt;
    opt.zero_frame = 1;
    opt.exclude = {2};
    const auto poses = fap::eval::reference_poses(frames, kCamera, opt);
    EXPECT_NEAR(poses[0].angles.yaw, 5, 1e-3);
    EXPECT_EQ(poses[1].angles.yaw, 0);
    EXPECT_FALSE(poses[2].valid);
    opt.zero_frame = 2;
    EXPECT_THROW((void)fap::eval::reference_poses(frames, kCamera, opt), fap::InputError);
    opt.zero_frame = 3;
    EXPECT_THROW((void)fap::eval::reference_poses(frames, kCamera, opt), fap::InputError);
}

TEST(PoseReference, a_frame_the_face_does_not_explain_is_left_out) {
    const cv::Matx33d base = base_rotation();
    std::vector<Landmarks> frames = {view({}, base), view({3, 0, 0}, base)};
    frames[1][67] += cv::Point2d(0, 40);  // the nose tip 40 px off
    const auto poses = fap::eval::reference_poses(frames, kCamera);
    EXPECT_FALSE(poses[1].valid);
    EXPECT_GT(poses[1].rms_px, 6);
}

TEST(PoseReference, leave_out_must_name_a_rigid_point_and_keep_six) {
    const std::vector<Landmarks> frames = {view({}, base_rotation())};
    fap::eval::ReferenceOptions opt;
    opt.leave_out = {31};  // a pupil: never fitted
    EXPECT_THROW((void)fap::eval::reference_poses(frames, kCamera, opt), fap::UsageError);
    opt.leave_out = {27, 29, 32, 34, 67};
    EXPECT_THROW((void)fap::eval::reference_poses(frames, kCamera, opt), fap::UsageError);
    opt.leave_out = {67};
    EXPECT_NO_THROW((void)fap::eval::reference_poses(frames, kCamera, opt));
}

TEST(PoseReference, compare_axis_gives_r_error_bias_and_the_longest_hold) {
    std::vector<double> ref(40), cand(40);
    for (std::size_t k = 0; k < ref.size(); ++k) {
        ref[k] = 10 * std::sin(0.3 * static_cast<double>(k));
        cand[k] = ref[k] + 2;
    }
    for (std::size_t k = 21; k < 28; ++k) {
        cand[k] = cand[20];  // held for frames 20-27: 8 frames with one value
    }
    cand[5] = NAN;
    const auto f = fap::eval::compare_axis(ref, cand, {0, 39});
    EXPECT_EQ(f.n, 39u);
    EXPECT_EQ(f.longest_hold, 8u);
    EXPECT_EQ(f.longest_hold_from, 20u);
    EXPECT_GT(f.r, 0.5);
    EXPECT_LT(f.r, 0.99);
    const auto g = fap::eval::compare_axis(ref, cand, {0, 19});
    EXPECT_EQ(g.n, 19u);
    EXPECT_NEAR(g.r, 1.0, 1e-12);
    EXPECT_NEAR(g.bias, 2.0, 1e-12);
    EXPECT_NEAR(g.mean_abs, 2.0, 1e-12);
    EXPECT_EQ(g.longest_hold, 1u);
    const auto none = fap::eval::compare_axis(ref, cand, {50, 60});
    EXPECT_EQ(none.n, 0u);
    EXPECT_TRUE(std::isnan(none.r));
}

TEST(PoseReference, frame_noise_measures_white_noise_on_slow_motion) {
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0, 0.2);
    std::vector<double> s(3000);
    for (std::size_t k = 0; k < s.size(); ++k) {
        s[k] = 15 * std::sin(0.02 * static_cast<double>(k)) + noise(rng);
    }
    EXPECT_NEAR(fap::eval::frame_noise(s, {0, 2999}), 0.2, 0.02);
    std::vector<double> smooth(100);
    for (std::size_t k = 0; k < smooth.size(); ++k) {
        smooth[k] = 0.5 * static_cast<double>(k);  // a steady turn: no noise
    }
    EXPECT_LT(fap::eval::frame_noise(smooth, {0, 99}), 1e-9);
    EXPECT_TRUE(std::isnan(fap::eval::frame_noise(smooth, {0, 1})));
}

TEST(PoseReference, parse_frame_range) {
    const auto r = fap::eval::parse_frame_range("2500-4997");
    EXPECT_EQ(r.first, 2500u);
    EXPECT_EQ(r.last, 4997u);
    for (const char* bad : {"", "2500", "2500-", "-4997", "10-5", "a-b", "1-2-3", "+1-5"}) {
        EXPECT_THROW((void)fap::eval::parse_frame_range(bad), fap::UsageError) << bad;
    }
}

class PoseReferenceFile : public fap::testing::TempFolderTest {
protected:
    std::filesystem::path write(const std::string& text) {
        const auto p = dir_ / "gt.txt";
        std::ofstream(p) << text;
        return p;
    }
    static std::string row(int frame, int points = 68) {
        std::string s = std::to_string(frame);
        for (int i = 0; i < points; ++i) {
            s += " " + std::to_string(i) + ".5 " + std::to_string(2 * i);
        }
        return s + "\n";
    }
    static std::string message_of(const std::filesystem::path& p) {
        try {
            (void)fap::eval::read_fgnet_68(p);
        } catch (const fap::InputError& e) {
            return e.what();
        }
        return "";
    }
};

TEST_F(PoseReferenceFile, reads_rows_after_comments) {
    const auto frames = fap::eval::read_fgnet_68(write("# a comment\n" + row(0) + row(1)));
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames[1][3], cv::Point2d(3.5, 6));
}

TEST_F(PoseReferenceFile, names_the_file_and_line_of_a_bad_row) {
    EXPECT_NE(
            message_of(write(row(0) + row(1, 67))).find("gt.txt:2: expected a frame number and 68"),
            std::string::npos);
    EXPECT_NE(message_of(write(row(0) + row(1, 69))).find("gt.txt:2"), std::string::npos);
    EXPECT_NE(message_of(write(row(0) + row(1) + "2 1 2 x\n")).find("gt.txt:3"), std::string::npos);
    EXPECT_NE(message_of(write(row(0) + row(1) + " 7\n")).find("gt.txt:3"), std::string::npos);
    EXPECT_NE(message_of(write(row(0) + row(2))).find("gt.txt:2: expected frame 1, found frame 2"),
              std::string::npos);
    EXPECT_NE(message_of(write("# only a comment\n")).find("has no frame"), std::string::npos);
    EXPECT_NE(message_of(dir_ / "missing.txt").find("cannot read the annotation"),
              std::string::npos);
}

}  // namespace
