// SPDX-License-Identifier: MIT
// fap_avatar: each row family of the FAP -> ARKit / VRM table on a known FAP, the inverse, the
// name spellings, and the Unity head pose (sign and norm).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>

#include "fap/avatar/unity_pose.hpp"
#include "fap/avatar/vmc_mapping.hpp"
#include "fap/fap_table.hpp"

namespace {

using fap::FapFrame;
using fap::avatar::NameSet;

float value_of(const FapFrame& f, NameSet set, std::string_view name) {
    for (const auto& b : fap::avatar::to_blend(f, set)) {
        if (b.name == name) {
            return b.value;
        }
    }
    ADD_FAILURE() << "no " << name << " in " << fap::avatar::to_string(set);
    return -1;
}

FapFrame with(std::initializer_list<std::pair<int, int>> faps) {
    FapFrame f;
    for (const auto& [n, v] : faps) {
        f.set(n, v);
    }
    return f;
}

TEST(NameSets, hold_the_published_names_once_each) {
    EXPECT_EQ(fap::avatar::names(NameSet::Arkit).size(), 52u);
    EXPECT_EQ(fap::avatar::names(NameSet::Vrm0).size(), 16u);
    EXPECT_EQ(fap::avatar::names(NameSet::Vrm1).size(), 17u);
    for (const auto set : {NameSet::Arkit, NameSet::Vrm0, NameSet::Vrm1}) {
        const auto n = fap::avatar::names(set);
        EXPECT_EQ(std::set<std::string_view>(n.begin(), n.end()).size(), n.size());
        const auto values = fap::avatar::to_blend(FapFrame{}, set);
        ASSERT_EQ(values.size(), n.size());
        for (std::size_t i = 0; i < n.size(); ++i) {
            EXPECT_EQ(values[i].name, n[i]);
            EXPECT_EQ(values[i].value, 0.0f) << n[i] << ": the neutral face is all 0";
        }
    }
    EXPECT_EQ(fap::avatar::parse_name_set("arkit"), NameSet::Arkit);
    EXPECT_EQ(fap::avatar::parse_name_set("vrm1"), NameSet::Vrm1);
    EXPECT_FALSE(fap::avatar::parse_name_set("VRM0"));
}

TEST(NameSets, spellings_normalise_to_one_name) {
    using fap::avatar::normalise_name;
    EXPECT_EQ(normalise_name("eyeBlink_L"), "eyeblinkleft");
    EXPECT_EQ(normalise_name("EyeBlinkLeft"), "eyeblinkleft");
    EXPECT_EQ(normalise_name("eyeBlinkLeft"), "eyeblinkleft");
    EXPECT_EQ(normalise_name("mouthSmile_R"), "mouthsmileright");
    EXPECT_EQ(normalise_name("Blink_L"), normalise_name("blinkLeft"));
    EXPECT_EQ(normalise_name("JawOpen"), normalise_name("jawOpen"));
    // From a sender in any spelling the same FAP comes back.
    for (const char* name : {"JawOpen", "jawOpen", "jaw_open", "JAWOPEN"}) {
        EXPECT_EQ(fap::avatar::from_blend({{name, 0.5f}}).value(3), 540) << name;
    }
    EXPECT_EQ(fap::avatar::from_blend({{"eyeBlink_L", 1.0f}}).value(19), 1024);
    EXPECT_EQ(fap::avatar::from_blend({{"eyeBlink_L", 1.0f}}).value(20), 0);
}

TEST(EyeRows, a_left_only_blink_closes_the_left_eye_only) {
    const FapFrame f = with({{19, 1024}, {20, 0}, {21, 0}, {22, 0}});
    EXPECT_FLOAT_EQ(value_of(f, NameSet::Arkit, "EyeBlinkLeft"), 1);
    EXPECT_FLOAT_EQ(value_of(f, NameSet::Arkit, "EyeBlinkRight"), 0);
    EXPECT_FLOAT_EQ(value_of(f, NameSet::Vrm0, "Blink_L"), 1);
    EXPECT_FLOAT_EQ(value_of(f, NameSet::Vrm0, "Blink_R"), 0);
    EXPECT_FLOAT_EQ(value_of(f, NameSet::Vrm0, "Blink"), 0);
    EXPECT_FLOAT_EQ(value_of(f, NameSet::Vrm1, "blinkLeft"), 1);
    EXPECT_FLOAT_EQ(value_of(f, NameSet::Vrm1, "blinkRight"), 0);
    // Lids meet halfway: the upper lid down half the iris, the lower up half.
    const FapFrame half = with({{20, 512}, {22, 512}});
    EXPECT_FLOAT_EQ(value_of(half, NameSet::Arkit, "EyeBlinkRight"), 1);
    // A lower lid pulled down opens no eye: the upper lid alone closes it.
    EXPECT_FLOAT_EQ(value_of(with({{19, 512}, {21, -300}}), NameSet::Arkit, "EyeBlinkLeft"), 0.5f);
    // Both eyes closed: VRM's Blink, not the one-eyed presets.
    const FapFrame both = with({{19, 1024}, {20, 1024}});
    EXPECT_FLOAT_EQ(value_of(both, NameSet::Vrm0, "Blink"), 1);
    EXPECT_FLOAT_EQ(value_of(both, NameSet::Vrm0, "Blink_L"), 0);
}

TEST(EyeRows, squint_wide_and_gaze_follow_the_lids_and_eyeballs) {
    EXPECT_FLOAT_EQ(value_of(with({{21, 300}}), NameSet::Arkit, "EyeSquintLeft"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{21, 300}}), NameSet::Arkit, "EyeSquintRight"), 0);
    EXPECT_FLOAT_EQ(value_of(with({{20, -128}}), NameSet::Arkit, "EyeWideRight"), 0.5f);
    // +yaw turns both eyes to the face's own left: out for the left eye, in for the right.
    const FapFrame left = with({{23, 26180}, {24, 26180}});
    EXPECT_FLOAT_EQ(value_of(left, NameSet::Arkit, "EyeLookOutLeft"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(left, NameSet::Arkit, "EyeLookInRight"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(left, NameSet::Arkit, "EyeLookInLeft"), 0);
    EXPECT_FLOAT_EQ(value_of(left, NameSet::Vrm0, "LookLeft"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(left, NameSet::Vrm0, "LookRight"), 0);
    const FapFrame down = with({{25, 52360}, {26, -52360}});
    EXPECT_FLOAT_EQ(value_of(down, NameSet::Arkit, "EyeLookDownLeft"), 1);
    EXPECT_FLOAT_EQ(value_of(down, NameSet::Arkit, "EyeLookUpRight"), 1);
}

TEST(JawRows, open_thrust_and_shift) {
    const FapFrame open = with({{3, 540}});
    EXPECT_FLOAT_EQ(value_of(open, NameSet::Arkit, "JawOpen"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(open, NameSet::Vrm0, "A"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(open, NameSet::Vrm1, "aa"), 0.5f);
    // The jaw open, the lips still together (the inner-lip gap -(4 + 5) is 0): MouthClose.
    EXPECT_FLOAT_EQ(value_of(open, NameSet::Arkit, "MouthClose"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{3, 540}, {5, -540}}), NameSet::Arkit, "MouthClose"), 0);
    EXPECT_FLOAT_EQ(value_of(with({{3, 2000}}), NameSet::Arkit, "JawOpen"), 1) << "clamped";
    EXPECT_FLOAT_EQ(value_of(with({{14, 300}}), NameSet::Arkit, "JawForward"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{15, 100}}), NameSet::Arkit, "JawRight"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{15, 100}}), NameSet::Arkit, "JawLeft"), 0);
    EXPECT_FLOAT_EQ(value_of(with({{15, -100}}), NameSet::Arkit, "JawLeft"), 0.5f);
}

TEST(MouthRows, corners_lips_and_shapes) {
    EXPECT_FLOAT_EQ(value_of(with({{12, 300}}), NameSet::Arkit, "MouthSmileLeft"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{12, 300}}), NameSet::Arkit, "MouthSmileRight"), 0);
    EXPECT_FLOAT_EQ(value_of(with({{13, -300}}), NameSet::Arkit, "MouthFrownRight"), 0.5f);
    // Only the outer corner sent (a tracker's outer lip contour): it stands in.
    EXPECT_FLOAT_EQ(value_of(with({{59, 600}}), NameSet::Arkit, "MouthSmileLeft"), 1);
    EXPECT_FLOAT_EQ(value_of(with({{12, 300}, {13, 300}}), NameSet::Vrm0, "Fun"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{6, 150}}), NameSet::Arkit, "MouthStretchLeft"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{6, 150}, {7, 150}}), NameSet::Vrm0, "I"), 0.5f);
    // Both corners move to the face's left: the mouth does.
    const FapFrame shift = with({{6, 150}, {7, -150}});
    EXPECT_FLOAT_EQ(value_of(shift, NameSet::Arkit, "MouthLeft"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(shift, NameSet::Arkit, "MouthRight"), 0);
    // Corners inward with the lips together: pucker (U); with the lips apart: funnel (O).
    const FapFrame pucker = with({{6, -100}, {7, -100}});
    EXPECT_FLOAT_EQ(value_of(pucker, NameSet::Arkit, "MouthPucker"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(pucker, NameSet::Arkit, "MouthFunnel"), 0);
    EXPECT_FLOAT_EQ(value_of(pucker, NameSet::Vrm0, "U"), 0.5f);
    const FapFrame funnel = with({{6, -100}, {7, -100}, {4, -256}, {5, -256}});
    EXPECT_FLOAT_EQ(value_of(funnel, NameSet::Arkit, "MouthFunnel"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(funnel, NameSet::Vrm1, "oh"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{16, -540}}), NameSet::Arkit, "MouthRollLower"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{17, 540}}), NameSet::Arkit, "MouthShrugUpper"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{8, -300}}), NameSet::Arkit, "MouthUpperUpLeft"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{11, -300}}), NameSet::Arkit, "MouthLowerDownRight"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{8, 300}, {10, 600}}), NameSet::Arkit, "MouthPressLeft"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{8, 300}, {10, 600}}), NameSet::Arkit, "MouthPressRight"), 0);
}

TEST(UpperFaceRows, brows_cheeks_nose_tongue) {
    EXPECT_FLOAT_EQ(value_of(with({{31, 200}, {32, 200}}), NameSet::Arkit, "BrowInnerUp"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{35, 200}}), NameSet::Arkit, "BrowOuterUpLeft"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{35, 200}}), NameSet::Arkit, "BrowOuterUpRight"), 0);
    EXPECT_FLOAT_EQ(
            value_of(with({{32, -200}, {34, -200}, {36, -200}}), NameSet::Arkit, "BrowDownRight"),
            0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{39, 100}, {40, 100}}), NameSet::Arkit, "CheekPuff"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{41, 300}}), NameSet::Arkit, "CheekSquintLeft"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{61, 270}}), NameSet::Arkit, "NoseSneerLeft"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{61, 270}}), NameSet::Arkit, "NoseSneerRight"), 0);
    EXPECT_FLOAT_EQ(value_of(with({{63, 340}}), NameSet::Arkit, "NoseSneerRight"), 0.5f);
    EXPECT_FLOAT_EQ(value_of(with({{45, 540}}), NameSet::Arkit, "TongueOut"), 0.5f);
}

TEST(HighLevelRows, visemes_and_expressions_drive_the_vrm_presets) {
    FapFrame f;
    f.set_viseme({10, 11, 48, false});  // aa 48/63, E 15/63
    EXPECT_NEAR(value_of(f, NameSet::Vrm0, "A"), 48.0 / 63, 1e-6);
    EXPECT_NEAR(value_of(f, NameSet::Vrm0, "E"), 15.0 / 63, 1e-6);
    EXPECT_NEAR(value_of(f, NameSet::Vrm1, "ee"), 15.0 / 63, 1e-6);
    EXPECT_FLOAT_EQ(value_of(f, NameSet::Vrm0, "O"), 0);
    FapFrame g;
    g.set_viseme({13, 14, 63, false});  // pure oh
    EXPECT_FLOAT_EQ(value_of(g, NameSet::Vrm0, "O"), 1);
    EXPECT_FLOAT_EQ(value_of(g, NameSet::Vrm1, "ou"), 0);
    FapFrame e;
    e.set_expression({1, 63, 6, 21, false, false});  // joy, surprise a third
    EXPECT_FLOAT_EQ(value_of(e, NameSet::Vrm0, "Joy"), 1);
    EXPECT_FLOAT_EQ(value_of(e, NameSet::Vrm1, "happy"), 1);
    EXPECT_NEAR(value_of(e, NameSet::Vrm1, "surprised"), 1.0 / 3, 1e-6);
    EXPECT_FLOAT_EQ(value_of(e, NameSet::Vrm0, "Sorrow"), 0);
    FapFrame s;
    s.set_expression({2, 63, 3, 63, false, false});
    EXPECT_FLOAT_EQ(value_of(s, NameSet::Vrm0, "Sorrow"), 1);
    EXPECT_FLOAT_EQ(value_of(s, NameSet::Vrm1, "angry"), 1);
    // Back: the emotions as FAP 2, E as FAP 1.
    const FapFrame back = fap::avatar::from_blend({{"happy", 1.0f}, {"surprised", 0.5f}});
    ASSERT_TRUE(back.has(2));
    EXPECT_EQ(back.expression.select1, 1);
    EXPECT_EQ(back.expression.intensity1, 63);
    EXPECT_EQ(back.expression.select2, 6);
    const FapFrame vowel = fap::avatar::from_blend({{"E", 1.0f}});
    ASSERT_TRUE(vowel.has(1));
    EXPECT_EQ(vowel.viseme.select1, 11);
    EXPECT_EQ(vowel.viseme.blend, 63);
}

TEST(AllRows, stay_in_the_unit_interval_for_any_frame) {
    std::mt19937 rng(7);
    for (int i = 0; i < 2000; ++i) {
        FapFrame f;
        for (int n = 3; n <= fap::kNumFaps; ++n) {
            const auto& info = fap::fap_info(n);
            std::uniform_int_distribution<int> d(info.min_value(), info.max_abs_value());
            f.set(n, d(rng));
        }
        f.set_viseme({static_cast<std::uint8_t>(rng() % 15), static_cast<std::uint8_t>(rng() % 15),
                      static_cast<std::uint8_t>(rng() % 64), false});
        f.set_expression({static_cast<std::uint8_t>(rng() % 7),
                          static_cast<std::uint8_t>(rng() % 64),
                          static_cast<std::uint8_t>(rng() % 7),
                          static_cast<std::uint8_t>(rng() % 64), false, false});
        for (const auto set : {NameSet::Arkit, NameSet::Vrm0, NameSet::Vrm1}) {
            for (const auto& b : fap::avatar::to_blend(f, set)) {
                ASSERT_GE(b.value, 0.0f) << b.name;
                ASSERT_LE(b.value, 1.0f) << b.name;
            }
        }
    }
}

// Each carried FAP, alone (with its twin for VRM, whose presets move a pair as one), comes back
// through the names: exactly on a side a name carries; carried_part says 0 on the other.
TEST(Inverse, brings_back_each_carried_fap) {
    for (const auto set : {NameSet::Arkit, NameSet::Vrm0, NameSet::Vrm1}) {
        for (const auto& c : fap::avatar::carried_faps(set)) {
            for (const int sign : {1, -1}) {
                const int v = sign * (c.fap >= 23 && c.fap <= 26 ? 20000 : 200);
                FapFrame f;
                f.set(c.fap, v);
                if (c.twin) {
                    f.set(c.twin, v);
                }
                std::map<std::string, float, std::less<>> sent;
                for (const auto& b : fap::avatar::to_blend(f, set)) {
                    sent[std::string(b.name)] = b.value;
                }
                int back = fap::avatar::from_blend(sent).value(c.fap);
                if (c.fap >= 23 && c.fap <= 26) {  // the eyes come back as bones
                    const bool left = c.fap % 2 == 1;
                    const auto a = fap::avatar::eye_angles(fap::avatar::eye_rotation(f, left));
                    back = c.fap <= 24 ? a.yaw : a.pitch;
                }
                const std::string what = std::string(fap::avatar::to_string(set)) + " FAP " +
                                         std::to_string(c.fap) + " = " + std::to_string(v);
                if (sign == 1 ? c.positive : c.negative) {
                    EXPECT_NEAR(back, v, 2) << what;
                    EXPECT_EQ(fap::avatar::carried_part(c, f), v) << what;
                } else {
                    EXPECT_EQ(fap::avatar::carried_part(c, f), 0) << what;
                    // Not this FAP's own name (e.g. BrowDown, the mean of the whole brow): never
                    // the other way, never more.
                    EXPECT_TRUE(back * v >= 0 && std::abs(back) <= std::abs(v) + 2) << what;
                }
            }
        }
    }
    // A pair that moves apart comes back as its mean in VRM.
    FapFrame apart;
    apart.set(6, 300);
    apart.set(7, 100);
    std::map<std::string, float, std::less<>> sent;
    for (const auto& b : fap::avatar::to_blend(apart, NameSet::Vrm0)) {
        sent[std::string(b.name)] = b.value;
    }
    EXPECT_NEAR(fap::avatar::from_blend(sent).value(6), 200, 2);
    EXPECT_NEAR(fap::avatar::carried_part({6, true, true, 7}, apart), 200, 1e-9);
}

// Each ARKit morph target's FAPs make its own name full through the table, on its own side.
TEST(ArkitTargets, each_targets_faps_make_its_name_full) {
    for (const auto name : fap::avatar::names(NameSet::Arkit)) {
        const FapFrame f = fap::avatar::arkit_target(name);
        if (name.starts_with("MouthDimple")) {
            EXPECT_EQ(f.count(), 0) << name << ": no FAP moves it";
            continue;
        }
        if (name == "MouthClose") {
            EXPECT_FLOAT_EQ(value_of(f, NameSet::Arkit, "MouthClose"), 1);
            EXPECT_FLOAT_EQ(
                    value_of(fap::avatar::arkit_target("JawOpen"), NameSet::Arkit, "MouthClose"), 0)
                    << "JawOpen's target opens the lips with the jaw";
            continue;
        }
        EXPECT_FLOAT_EQ(value_of(f, NameSet::Arkit, name), 1) << name;
        if (name.ends_with("Left") || name.ends_with("Right")) {
            const bool left = name.ends_with("Left");
            const std::string other = std::string(name.substr(0, name.size() - (left ? 4 : 5))) +
                                      (left ? "Right" : "Left");
            EXPECT_FLOAT_EQ(value_of(f, NameSet::Arkit, other), 0) << name << " moved " << other;
        }
    }
    EXPECT_THROW((void)fap::avatar::arkit_target("jawOpen"), std::out_of_range);
}

TEST(UnityPose, twenty_degrees_of_head_yaw_turns_the_head_to_its_own_left_in_unity) {
    const double rad = 20 * M_PI / 180;
    FapFrame f;
    f.set(49, static_cast<int>(std::lround(rad * 1e5)));  // head_yaw +: to the face's own left
    const auto q = fap::avatar::head_rotation(f);
    EXPECT_NEAR(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, 1e-9);
    // Unity: about +Y (up), negative = counter-clockwise seen from above = toward the avatar's
    // own left (-X for an avatar facing +Z). Quaternion.Euler(0, -20, 0).
    EXPECT_NEAR(q.y, -std::sin(rad / 2), 1e-5);
    EXPECT_NEAR(q.w, std::cos(rad / 2), 1e-5);
    EXPECT_NEAR(q.x, 0, 1e-12);
    EXPECT_NEAR(q.z, 0, 1e-12);
    // The avatar's forward (+Z) rotated by q points to -X, its own left.
    const double fx = 2 * (q.x * q.z + q.y * q.w);
    EXPECT_LT(fx, -0.3);
    EXPECT_EQ(fap::avatar::head_angles(q).yaw, f.value(49));
}

TEST(UnityPose, pitch_down_and_roll_right_have_unity_signs) {
    // head_pitch + is down: Unity's +X rotation tips the forward vector down (-Y).
    FapFrame p;
    p.set(48, 17453);  // 10 degrees
    const auto qp = fap::avatar::head_rotation(p);
    EXPECT_GT(qp.x, 0);
    const double fy = 2 * (qp.y * qp.z - qp.x * qp.w);
    EXPECT_LT(fy, -0.1);
    // head_roll + tilts the top to the face's right: +X in Unity, a negative Z rotation.
    FapFrame r;
    r.set(50, 17453);
    const auto qr = fap::avatar::head_rotation(r);
    EXPECT_LT(qr.z, 0);
    const double up_x = 2 * (qr.x * qr.y - qr.z * qr.w);
    EXPECT_GT(up_x, 0.1);
    // The three together come back as they went.
    FapFrame all;
    all.set(48, -12000);
    all.set(49, 30000);
    all.set(50, 8000);
    const auto a = fap::avatar::head_angles(fap::avatar::head_rotation(all));
    EXPECT_NEAR(a.pitch, -12000, 1);
    EXPECT_NEAR(a.yaw, 30000, 1);
    EXPECT_NEAR(a.roll, 8000, 1);
    // Eyes: yaw to the face's left is Unity's negative Y as for the head.
    FapFrame e;
    e.set(23, 20000);
    e.set(25, 10000);
    const auto qe = fap::avatar::eye_rotation(e, true);
    EXPECT_LT(qe.y, 0);
    const auto back = fap::avatar::eye_angles(qe);
    EXPECT_NEAR(back.yaw, 20000, 1);
    EXPECT_NEAR(back.pitch, 10000, 1);
    EXPECT_NEAR(fap::avatar::eye_rotation(e, false).w, 1, 1e-12) << "the right eye did not move";
}

}  // namespace
