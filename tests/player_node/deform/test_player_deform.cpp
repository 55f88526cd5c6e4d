// SPDX-License-Identifier: MIT
// player_deform: FAPs moving the default head as MPEG-4 says, and the viseme/expression tables.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>

#include "face_fixture.hpp"
#include "fap/error.hpp"
#include "fap/fap_file.hpp"
#include "fap/fapu.hpp"
#include "player/deformer.hpp"
#include "player/expression_tables.hpp"
#include "player/head_model.hpp"

namespace {
using namespace player_test;

TEST(Deformer, empty_frame_leaves_the_mesh_neutral) {
    const auto pos = deform(fap::FapFrame{});
    for (std::size_t i = 0; i < pos.size(); ++i) {
        ASSERT_EQ(pos[i], head().positions[i]) << i;
    }
    fap::FapFrame zeros;
    for (int n = 3; n <= fap::kNumFaps; ++n) {
        zeros.set(n, 0);
    }
    EXPECT_EQ(deform(zeros), head().positions);
}

TEST(Deformer, open_jaw_lowers_the_chin_by_value_times_mns) {
    const double mns = deformer().fapu().mns0;
    for (const int v : {100, 400, 800}) {
        const auto s = deformer().deformed_feature_points(frame_with({{3, v}}));
        const auto n = head().feature_points();
        EXPECT_NEAR(fp_of(n, "2.1").y - fp_of(s, "2.1").y, v * mns / 1024.0, 2e-5) << v;
        EXPECT_NEAR(fp_of(s, "2.1").x, fp_of(n, "2.1").x, 1e-6);
        // The upper lip and the upper teeth stay; the lower teeth go down with the jaw.
        EXPECT_LT(dist(fp_of(s, "2.2"), fp_of(n, "2.2")), 1e-6);
        EXPECT_LT(dist(fp_of(s, "9.10"), fp_of(n, "9.10")), 1e-6);
        EXPECT_LT(fp_of(s, "9.11").y, fp_of(n, "9.11").y - 0.3 * v * mns / 1024.0);
        EXPECT_LT(fp_of(s, "2.3").y, fp_of(n, "2.3").y - 0.3 * v * mns / 1024.0);
    }
}

TEST(Deformer, lip_faps_move_their_point_by_the_value_and_only_their_lip) {
    const auto n = head().feature_points();
    const double mns = deformer().fapu().mns0;
    const auto s = deformer().deformed_feature_points(frame_with({{4, 300}}));  // lower_t_midlip
    EXPECT_NEAR(fp_of(n, "2.2").y - fp_of(s, "2.2").y, 300 * mns / 1024.0, 1e-5);
    EXPECT_LT(dist(fp_of(s, "2.3"), fp_of(n, "2.3")), 1e-7);  // the lower lip does not follow
    EXPECT_LT(dist(fp_of(s, "8.2"), fp_of(n, "8.2")), 1e-7);
    const auto b = deformer().deformed_feature_points(frame_with({{5, 300}}));  // raise_b_midlip
    EXPECT_NEAR(fp_of(b, "2.3").y - fp_of(n, "2.3").y, 300 * mns / 1024.0, 1e-5);
    EXPECT_LT(dist(fp_of(b, "2.2"), fp_of(n, "2.2")), 1e-7);
}

TEST(Deformer, opposite_signs_move_opposite_ways) {
    for (const int fap : {4, 5, 6, 12, 31, 37, 41, 51, 53, 59, 61, 63, 65, 67}) {
        const auto& info = fap::fap_info(fap);
        const auto id = fap::fp(info.feature_point);
        const auto n = head().feature_points().at(id);
        const auto p = deformer().deformed_feature_points(frame_with({{fap, 200}})).at(id);
        const auto m = deformer().deformed_feature_points(frame_with({{fap, -200}})).at(id);
        const fap::Vec3 dp{p.x - n.x, p.y - n.y, p.z - n.z}, dm{m.x - n.x, m.y - n.y, m.z - n.z};
        const double along_p =
                dp.x * info.direction.x + dp.y * info.direction.y + dp.z * info.direction.z;
        const double along_m =
                dm.x * info.direction.x + dm.y * info.direction.y + dm.z * info.direction.z;
        EXPECT_GT(along_p, 0) << info.name;
        EXPECT_LT(along_m, 0) << info.name;
        EXPECT_NEAR(along_p, -along_m, 1e-6) << info.name;
        const double expected = 200 * deformer().fapu().distance(info.unit) / 1024.0;
        EXPECT_NEAR(along_p, expected, 0.02 * expected) << info.name;
    }
}

// The FAPs the tracker sends for mouth width, lip corners, brows and the jaw: each moves its
// feature point's vertex by value x its FAPU along its direction, alone, with its inner/outer
// sibling at the same value (as the tracker sends 6 with 53, 12 with 59), the three brow points
// of a side together, and the stretch with the jaw open. The tolerance is 1 %: at its own vertex
// a region's weight is 1 less (1e-6 m / d)^2 of a neighbouring region d away (2.4 and 8.3 are
// 3 mm apart: 1e-7), and float positions add about 1e-7 m; 1 % of a 4 mm move is 0.04 mm, under
// a tenth of a pixel at 640x480.
TEST(Deformer, each_feature_point_moves_by_its_fap_times_its_fapu) {
    const auto n = head().feature_points();
    const auto check = [&](std::initializer_list<std::pair<int, int>> faps, const char* what) {
        const auto s = deformer().deformed_feature_points(frame_with(faps));
        for (const auto& [fap, v] : faps) {
            const auto& info = fap::fap_info(fap);
            const auto id = fap::fp(info.feature_point);
            const fap::Vec3 a = n.at(id), b = s.at(id);
            const fap::Vec3 d{b.x - a.x, b.y - a.y, b.z - a.z};
            const double expected = v * deformer().fapu().distance(info.unit) / 1024.0;
            if (fap == 3) {  // the jaw turns: 2.1 drops by the value (and goes back a little)
                EXPECT_NEAR(-d.y, expected, 0.01 * std::abs(expected)) << what << " fap 3";
                EXPECT_NEAR(d.x, 0, 1e-6) << what << " fap 3";
                continue;
            }
            const auto& u = info.direction;
            const double along = d.x * u.x + d.y * u.y + d.z * u.z;
            EXPECT_NEAR(along, expected, 0.01 * std::abs(expected))
                    << what << ": fap " << fap << " " << info.name << " = " << v;
        }
    };
    for (const int v : {-300, -100, 100, 300}) {
        for (const int fap : {3, 6, 7, 12, 13, 31, 32, 33, 34, 35, 36, 53, 54, 59, 60}) {
            check({{fap, v}}, "alone");
        }
        check({{6, v}, {53, v}, {7, v}, {54, v}}, "inner and outer stretch");
        check({{12, v}, {59, v}, {13, v}, {60, v}}, "inner and outer raise");
        check({{6, v}, {53, v}, {12, v}, {59, v}}, "stretch and raise");
        check({{31, v}, {33, v}, {35, v}}, "left brow");
        check({{32, v}, {34, v}, {36, v}}, "right brow");
        check({{3, 400}, {6, v}, {53, v}, {7, v}, {54, v}}, "stretch with the jaw open");
    }
}

TEST(Deformer, a_lip_corner_fap_is_its_points_height_whatever_the_jaw_does) {
    // Lip FAPs are absolute displacements of their own point (an unsent one is 0): a tracker
    // measures the corner where it is, jaw and all, so the jaw must not drag the corner too (the
    // avatar's corners fell as the mouth opened and its mouth narrowed while the person's widened).
    const double mns = deformer().fapu().mns0;
    const auto n = head().feature_points();
    for (const int fap : {12, 13, 59, 60}) {
        const auto id = fap::parse_feature_point(fap::fap_info(fap).feature_point);
        ASSERT_TRUE(id);
        for (const int raise : {0, 150, -150}) {
            const auto s = deformer().deformed_feature_points(frame_with({{3, 700}, {fap, raise}}));
            EXPECT_NEAR(s.at(*id).y - n.at(*id).y, raise * mns / 1024.0, 0.03 * mns)
                    << "FAP " << fap << " = " << raise << " with the jaw open";
        }
    }
}

TEST(Deformer, eyelids_close_fully_at_the_mpeg4_closing_value) {
    const auto n = head().feature_points();
    // close_t + close_b = 1024 IRISD: the lids meet wherever the split is.
    for (const auto& [top, bottom] :
         {std::pair{1024, 0}, std::pair{512, 512}, std::pair{700, 324}}) {
        const auto s = deformer().deformed_feature_points(
                frame_with({{19, top}, {21, bottom}, {20, top}, {22, bottom}}));
        EXPECT_LT(dist(fp_of(s, "3.1"), fp_of(s, "3.3")), 5e-5) << top << "/" << bottom;
        EXPECT_LT(dist(fp_of(s, "3.2"), fp_of(s, "3.4")), 5e-5) << top << "/" << bottom;
    }
    // Half closed: the top lid went down half an iris; the lids slide over, not into, the eye.
    const auto h = deformer().deformed_feature_points(frame_with({{19, 512}}));
    EXPECT_NEAR(fp_of(n, "3.1").y - fp_of(h, "3.1").y, 0.5 * deformer().fapu().irisd0, 1e-5);
    EXPECT_GT(fp_of(h, "3.1").z, fp_of(n, "3.5").z - 0.003);
}

TEST(Deformer, a_closing_lid_slides_over_an_eyeball_it_starts_inside) {
    // A clone fitted to a photo can leave the lid's skin inside the eyeball's sphere; closed, that
    // lid must still cover the eye (it once sank into it and the iris showed through).
    FaceMesh m = head();
    const double irisd0 = deformer().fapu().irisd0;
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        if (m.parts[v] == Part::UpperLeftLid) {
            m.positions[v * 3 + 2] -= static_cast<float>(0.15 * irisd0);
        }
    }
    const Deformer d(m);
    std::vector<float> pos(m.positions.size()), nrm(m.positions.size());
    d.apply(frame_with({{19, 1024}}), pos, nrm);
    int over_the_eye = 0;
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        if (m.parts[v] != Part::UpperLeftLid) {
            continue;
        }
        // The eyeball's front under this lid vertex: its nearest eyeball vertex across the face.
        double best = 1e9, eye_z = 0;
        for (std::size_t e = 0; e < m.vertex_count(); ++e) {
            const Part p = m.parts[e];
            if (p != Part::LeftEyeWhite && p != Part::LeftIris && p != Part::LeftPupil) {
                continue;
            }
            const double dxy = std::hypot(pos[e * 3] - pos[v * 3], pos[e * 3 + 1] - pos[v * 3 + 1]);
            if (dxy < best) {
                best = dxy;
                eye_z = pos[e * 3 + 2];
            }
        }
        if (best < 0.1 * irisd0) {
            ++over_the_eye;
            EXPECT_GT(pos[v * 3 + 2], eye_z) << "lid vertex " << v << " is inside the eyeball";
        }
    }
    EXPECT_GT(over_the_eye, 3);
    const auto s = d.deformed_feature_points(frame_with({{19, 1024}}));
    EXPECT_NEAR(fp_of(s, "3.1").y, fp_of(s, "3.3").y, 0.01 * irisd0);  // they meet
}

TEST(Deformer, a_lid_fap_moves_only_its_lid) {
    const auto pos = deform(frame_with({{19, 600}}));
    for (std::size_t v = 0; v < head().vertex_count(); ++v) {
        const double d = std::hypot(pos[v * 3] - head().positions[v * 3],
                                    pos[v * 3 + 1] - head().positions[v * 3 + 1],
                                    pos[v * 3 + 2] - head().positions[v * 3 + 2]);
        if (d > 1e-7) {
            EXPECT_EQ(head().parts[v], Part::UpperLeftLid) << v;
        }
    }
}

TEST(Deformer, head_rotation_moves_the_nose_tip_along_an_arc_about_7_1) {
    const auto n = head().feature_points();
    const auto pivot = fp_of(n, "7.1");
    const auto tip = fp_of(n, "9.3");
    const double angle = 0.2;                                                      // rad
    const auto s = deformer().deformed_feature_points(frame_with({{49, 20000}}));  // yaw left
    const auto t = fp_of(s, "9.3");
    // Yaw about +y: y kept, distance to the pivot kept, turned toward +x by the angle.
    EXPECT_NEAR(t.y, tip.y, 1e-6);
    EXPECT_NEAR(dist(t, pivot), dist(tip, pivot), 1e-6);
    const double a0 = std::atan2(tip.x - pivot.x, tip.z - pivot.z);
    const double a1 = std::atan2(t.x - pivot.x, t.z - pivot.z);
    EXPECT_NEAR(a1 - a0, angle, 1e-5);
    // Pitch down: the nose tip goes down.
    const auto p = deformer().deformed_feature_points(frame_with({{48, 15000}}));
    EXPECT_LT(fp_of(p, "9.3").y, tip.y - 0.01);
    EXPECT_NEAR(dist(fp_of(p, "9.3"), pivot), dist(tip, pivot), 1e-6);
}

TEST(Deformer, eyeballs_rotate_rigidly_about_their_centre) {
    const auto n = head().feature_points();
    const auto s = deformer().deformed_feature_points(frame_with({{23, 30000}, {24, 30000}}));
    EXPECT_GT(fp_of(s, "3.5").x, fp_of(n, "3.5").x + 0.003);  // both look to the left
    EXPECT_GT(fp_of(s, "3.6").x, fp_of(n, "3.6").x + 0.003);
    EXPECT_LT(dist(fp_of(s, "3.1"), fp_of(n, "3.1")), 1e-7);  // lids stay
}

TEST(ExpressionTables, visemes_and_expressions_are_in_range) {
    for (int v = 0; v < fap::kNumVisemes; ++v) {
        fap::FapFrame f;
        for (const auto& e : player::viseme_faps(v).entries) {
            if (e.fap != 0) {
                f.set(e.fap, e.value);
            }
        }
        EXPECT_TRUE(fap::range_violations(f).empty()) << "viseme " << v;
        EXPECT_EQ(v == 0, f.count() == 0) << v;
    }
    for (int x = 0; x < fap::kNumExpressions; ++x) {
        fap::FapFrame f;
        for (const auto& e : player::expression_faps(x).entries) {
            if (e.fap != 0) {
                f.set(e.fap, e.value);
            }
        }
        EXPECT_TRUE(fap::range_violations(f).empty()) << "expression " << x;
        EXPECT_EQ(x == 0, f.count() == 0) << x;
    }
    EXPECT_THROW((void)player::viseme_faps(15), std::out_of_range);
    EXPECT_THROW((void)player::expression_faps(-1), std::out_of_range);
}

TEST(ExpressionTables, high_level_faps_blend_as_the_standard_says) {
    fap::FapFrame f;
    f.set_viseme({10, 1, 21, false});  // 1/3 aa + 2/3 PP
    const auto v = Deformer::resolve_faps(f);
    double aa = 0, pp = 0;
    for (const auto& e : player::viseme_faps(10).entries) {
        aa += e.fap == 3 ? e.value : 0;
    }
    for (const auto& e : player::viseme_faps(1).entries) {
        pp += e.fap == 3 ? e.value : 0;
    }
    EXPECT_NEAR(v[3], aa * 21 / 63.0 + pp * 42 / 63.0, 1e-9);
    fap::FapFrame g;
    g.set_expression({1, 63, 0, 0, false, false});
    g.set(3, 7);  // an explicit low-level FAP wins over the table
    const auto w = Deformer::resolve_faps(g);
    EXPECT_EQ(w[3], 7);
    EXPECT_GT(w[12], 0);  // joy raises the lip corners
    // And the joyful face deforms: the corners go up.
    const auto n = head().feature_points();
    const auto s = deformer().deformed_feature_points(g);
    EXPECT_GT(fp_of(s, "8.3").y, fp_of(n, "8.3").y + 0.001);
}

TEST(Deformer, real_fap_files_deform_plausibly) {
#ifndef FAP_SHARED_DATA
    GTEST_SKIP() << "FAP_SHARED_DATA not defined";
#else
    const std::filesystem::path dir = std::filesystem::path(FAP_SHARED_DATA) / "fap";
    if (!std::filesystem::exists(dir)) {
        GTEST_SKIP() << dir << " not found";
    }
    std::vector<float> pos(head().positions.size()), nrm(pos.size());
    int files = 0;
    for (const char* name : {"xface-new/joy.fap", "xface-new/anger.fap", "xface-new/fear.fap",
                             "xface-new/disgust.fap", "greta/AU_Interpolation_2.fap"}) {
        const auto path = dir / name;
        if (!std::filesystem::exists(path)) {
            continue;
        }
        ++files;
        const auto anim = fap::read_fap_file(path);
        double worst = 0;
        for (const auto& frame : anim.frames) {
            // Head rotation moves the whole head a lot; judge the face without it.
            fap::FapFrame f = frame;
            for (const int n : {48, 49, 50}) {
                f.clear(n);
            }
            deformer().apply(f, pos, nrm);
            for (const float p : pos) {
                ASSERT_TRUE(std::isfinite(p)) << name;
            }
            for (const float p : nrm) {
                ASSERT_TRUE(std::isfinite(p)) << name;
            }
            worst = std::max(worst, max_displacement(pos));
            deformer().apply(frame, pos, nrm);
            for (const float p : pos) {
                ASSERT_TRUE(std::isfinite(p)) << name;
            }
        }
        EXPECT_LT(worst, 0.04) << name;   // no vertex moves more than 4 cm (jaw wide open)
        EXPECT_GT(worst, 0.001) << name;  // and the file does animate the face
    }
    if (files == 0) {
        GTEST_SKIP() << "no .fap files in " << dir;
    }
#endif
}

TEST(Deformer, rejects_a_mesh_without_fapu_points) {
    FaceMesh m;
    m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    m.indices = {0, 1, 2};
    m.parts.assign(3, Part::Skin);
    m.feature_vertex.fill(-1);
    EXPECT_THROW(Deformer{m}, fap::InputError);
}

}  // namespace
