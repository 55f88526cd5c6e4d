// SPDX-License-Identifier: MIT
// Tests of the default head, the FAP deformer, the expression tables and glTF I/O.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>

#include "fap/error.hpp"
#include "fap/fap_file.hpp"
#include "fap/fapu.hpp"
#include "player/deformer.hpp"
#include "player/expression_tables.hpp"
#include "player/gltf_io.hpp"
#include "player/head_model.hpp"

namespace {

using player::Deformer;
using player::FaceMesh;
using player::Part;

const FaceMesh& head() {
    static const FaceMesh kHead = player::make_default_head();
    return kHead;
}
const Deformer& deformer() {
    static const Deformer kDeformer(head());
    return kDeformer;
}

fap::Vec3 fp_of(const fap::FeaturePointSet& s, const char* id) { return s.at(fap::fp(id)); }
double dist(fap::Vec3 a, fap::Vec3 b) { return std::hypot(a.x - b.x, a.y - b.y, a.z - b.z); }

fap::FapFrame frame_with(std::initializer_list<std::pair<int, int>> faps) {
    fap::FapFrame f;
    for (const auto& [n, v] : faps) {
        f.set(n, v);
    }
    return f;
}

std::vector<float> deform(const fap::FapFrame& f, std::vector<float>* normals = nullptr) {
    std::vector<float> pos(head().positions.size()), nrm(head().positions.size());
    deformer().apply(f, pos, nrm);
    if (normals != nullptr) {
        *normals = nrm;
    }
    return pos;
}

double max_displacement(const std::vector<float>& pos) {
    double m = 0;
    for (std::size_t i = 0; i + 2 < pos.size(); i += 3) {
        m = std::max(m, double(std::hypot(pos[i] - head().positions[i],
                                          pos[i + 1] - head().positions[i + 1],
                                          pos[i + 2] - head().positions[i + 2])));
    }
    return m;
}

std::filesystem::path temp_path(const std::string& name) {
    return std::filesystem::temp_directory_path() /
           ("fapcast_test_" + std::to_string(::getpid()) + "_" + name);
}

TEST(DefaultHead, every_feature_point_maps_to_a_valid_vertex) {
    const auto& m = head();
    for (std::size_t i = 0; i < fap::kNumFeaturePoints; ++i) {
        EXPECT_GE(m.feature_vertex[i], 0) << fap::feature_points()[i].id.str();
        EXPECT_LT(m.feature_vertex[i], static_cast<std::int32_t>(m.vertex_count()));
    }
    EXPECT_EQ(m.feature_points().count(), fap::kNumFeaturePoints);
}

TEST(DefaultHead, mesh_is_consistent_and_sized_for_real_time) {
    const auto& m = head();
    EXPECT_EQ(m.positions.size(), m.vertex_count() * 3);
    EXPECT_EQ(m.normals.size(), m.positions.size());
    EXPECT_EQ(m.parts.size(), m.vertex_count());
    EXPECT_EQ(m.indices.size() % 3, 0u);
    EXPECT_GT(m.triangle_count(), 5000u);
    EXPECT_LT(m.triangle_count(), 30000u);
    for (const auto i : m.indices) {
        ASSERT_LT(i, m.vertex_count());
    }
    for (const float f : m.positions) {
        ASSERT_TRUE(std::isfinite(f));
    }
    // Every part the renderer colours is present.
    for (int p = 0; p < player::kNumParts; ++p) {
        EXPECT_NE(std::find(m.parts.begin(), m.parts.end(), static_cast<Part>(p)), m.parts.end())
                << player::part_name(static_cast<Part>(p));
    }
}

// The renderer paints hair and brows from the detail fields; they must agree with the parts
// the deformer uses (0.5 is the border), and be linear-ish (not a 0/1 step) near it.
TEST(DefaultHead, detail_fields_agree_with_hair_and_brow_parts) {
    const auto& m = head();
    ASSERT_EQ(m.detail.size(), 2 * m.vertex_count());
    int hair = 0, brow = 0, soft = 0;
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        const float h = m.detail[2 * v], b = m.detail[2 * v + 1];
        switch (m.parts[v]) {
            case Part::Hair:
                EXPECT_GE(h, 0.5f) << v;
                ++hair;
                break;
            case Part::Brow:
                EXPECT_GE(b, 0.5f) << v;
                ++brow;
                break;
            case Part::Skin:
                EXPECT_LT(h, 0.5f) << v;
                EXPECT_LT(b, 0.5f) << v;
                break;
            default:
                break;
        }
        soft += (h > 0.05f && h < 0.95f) || (b > 0.05f && b < 0.95f) ? 1 : 0;
    }
    EXPECT_GT(hair, 100);
    EXPECT_GT(brow, 20);
    EXPECT_GT(soft, 50);  // vertices inside the transition bands
}

TEST(DefaultHead, fapu_are_those_of_an_adult_face) {
    const auto u = fap::Fapu::from_neutral(head().feature_points());
    EXPECT_NEAR(u.es0, 0.063, 0.004);      // pupil distance
    EXPECT_NEAR(u.irisd0, 0.011, 0.0015);  // iris diameter
    EXPECT_NEAR(u.ens0, 0.047, 0.006);
    EXPECT_NEAR(u.mns0, 0.021, 0.004);
    EXPECT_NEAR(u.mw0, 0.052, 0.005);
}

TEST(DefaultHead, is_the_reference_face_a_fap_replay_describes) {
    // tracker_node --input x.fap publishes fap::reference_neutral_points as its face: they must be
    // this head's, so its FAPU are the ones the player animates with.
    const auto s = head().feature_points();
    const fap::FeaturePointSet& ref = fap::reference_neutral_points();
    EXPECT_EQ(ref.count(), 8);
    for (const char* id : {"3.1", "3.3", "3.5", "3.6", "9.15", "2.2", "8.3", "8.4"}) {
        EXPECT_LT(dist(fp_of(s, id), ref.at(fap::fp(id))), 1e-8) << id;
    }
}

TEST(DefaultHead, neutral_face_follows_mpeg4) {
    const auto s = head().feature_points();
    // Lips in contact, eyes symmetric, axes: left is +x, up is +y, the nose points to +z.
    EXPECT_LT(dist(fp_of(s, "2.2"), fp_of(s, "2.3")), 1e-6);
    EXPECT_NEAR(fp_of(s, "3.5").x, -fp_of(s, "3.6").x, 1e-6);
    EXPECT_GT(fp_of(s, "3.5").x, 0);
    EXPECT_GT(fp_of(s, "9.3").z, fp_of(s, "3.5").z + 0.015);
    EXPECT_GT(fp_of(s, "4.3").y, fp_of(s, "3.1").y);
    EXPECT_GT(fp_of(s, "9.15").y, fp_of(s, "2.2").y);
    EXPECT_GT(fp_of(s, "2.2").y, fp_of(s, "2.1").y);
    // The lid opening is the iris diameter: the pupil sits midway between the lids.
    EXPECT_NEAR(fp_of(s, "3.5").y, 0.5 * (fp_of(s, "3.1").y + fp_of(s, "3.3").y), 0.0008);
    // Teeth touch; the tongue lies behind them.
    EXPECT_NEAR(fp_of(s, "9.10").y, fp_of(s, "9.11").y, 1e-4);
    EXPECT_LT(fp_of(s, "6.1").z, fp_of(s, "9.11").z);
}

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

TEST(Gltf, round_trip_keeps_everything) {
    FaceMesh m = head();
    player::MorphTarget t;
    t.name = "fap:open_jaw@512";
    t.deltas.assign(m.positions.size(), 0.0f);
    t.deltas[3 * static_cast<std::size_t>(m.vertex_of(fap::fp("2.1"))) + 1] = -0.01f;
    m.morph_targets.push_back(t);
    m.morph_targets.push_back({"smile", std::vector<float>(m.positions.size(), 0.001f)});
    for (const char* ext : {".glb", ".gltf"}) {
        const auto path = temp_path(std::string("head") + ext);
        player::write_gltf(m, path);
        const FaceMesh r = player::load_gltf(path);
        std::filesystem::remove(path);
        EXPECT_EQ(r.positions, m.positions) << ext;
        EXPECT_EQ(r.normals, m.normals) << ext;
        EXPECT_EQ(r.indices, m.indices) << ext;
        EXPECT_EQ(r.parts, m.parts) << ext;
        EXPECT_EQ(r.detail, m.detail) << ext;
        EXPECT_EQ(r.feature_vertex, m.feature_vertex) << ext;
        ASSERT_EQ(r.morph_targets.size(), 2u) << ext;
        EXPECT_EQ(r.morph_targets[0].name, "fap:open_jaw@512");
        EXPECT_EQ(r.morph_targets[0].deltas, m.morph_targets[0].deltas);
        EXPECT_EQ(r.morph_targets[1].name, "smile");
        EXPECT_EQ(r.morph_targets[1].deltas, m.morph_targets[1].deltas);
    }
}

// The from-bytes reader (fuzzing, tests) reads what the writer writes, as load_gltf does, and
// never a file: a buffer outside the bytes is an error naming the source.
TEST(Gltf, bytes_read_like_the_file_and_name_no_other_file) {
    const FaceMesh m = head();
    for (const bool binary : {true, false}) {
        const auto path = temp_path(binary ? "bytes.glb" : "bytes.gltf");
        player::write_gltf(m, path);
        const FaceMesh from_file = player::load_gltf(path);
        std::ifstream in(path, std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), {});
        EXPECT_EQ(bytes, player::format_gltf(m, binary));
        const FaceMesh r = player::parse_gltf(bytes, "memory");
        EXPECT_EQ(r.positions, from_file.positions) << binary;
        EXPECT_EQ(r.indices, from_file.indices) << binary;
        EXPECT_EQ(r.parts, from_file.parts) << binary;
        EXPECT_EQ(r.feature_vertex, from_file.feature_vertex) << binary;
        std::filesystem::remove(path);
    }
    // A .gltf whose buffer is a file that exists and holds the right bytes.
    const auto bin = temp_path("outside.bin");
    {
        const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
        std::ofstream(bin, std::ios::binary).write(reinterpret_cast<const char*>(xyz), sizeof xyz);
    }
    const std::string json =
            R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":")" + bin.string() +
            R"("}],"bufferViews":[{"buffer":0,"byteLength":36}],"accessors":[{"bufferView":0,)"
            R"("componentType":5126,"count":3,"type":"VEC3"}],"meshes":[{"primitives":[{)"
            R"("attributes":{"POSITION":0}}],"extras":{"mpeg4_feature_points":{"3.5":0}}}]})";
    try {
        (void)player::parse_gltf(json, "memory");
        ADD_FAILURE() << "a buffer outside the bytes was read";
    } catch (const fap::InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("glTF 'memory'"), std::string::npos) << msg;
        EXPECT_NE(msg.find("external files are not read"), std::string::npos) << msg;
    }
    std::filesystem::remove(bin);
}

TEST(Gltf, a_fap_named_morph_target_is_driven_by_its_fap) {
    FaceMesh m = head();
    const auto chin = static_cast<std::size_t>(m.vertex_of(fap::fp("2.1")));
    player::MorphTarget t{"fap:open_jaw@512", std::vector<float>(m.positions.size(), 0.0f)};
    t.deltas[chin * 3 + 1] = -0.01f;
    m.morph_targets.push_back(t);
    m.morph_targets.push_back({"free", std::vector<float>(m.positions.size(), 0.0f)});
    m.morph_targets[1].deltas[chin * 3] = 0.002f;
    Deformer d(m);
    EXPECT_EQ(d.morph_fap(0), 3);
    EXPECT_EQ(d.morph_fap(1), 0);
    std::vector<float> pos(m.positions.size()), nrm(pos.size());
    d.apply(frame_with({{3, 256}}), pos, nrm);  // half the target's value
    EXPECT_NEAR(pos[chin * 3 + 1], m.positions[chin * 3 + 1] - 0.005f, 1e-6);
    d.set_morph_weight(1, 0.5f);
    d.apply(fap::FapFrame{}, pos, nrm);
    EXPECT_NEAR(pos[chin * 3], m.positions[chin * 3] + 0.001f, 1e-6);
}

// The InputError message of loading `path` ("no error" when it loads).
std::string gltf_load_error(const std::filesystem::path& path) {
    try {
        (void)player::load_gltf(path);
    } catch (const fap::InputError& e) {
        return e.what();
    }
    return "no error";
}

// Issue 11, defect 7: an accessor count of 2e9 is an error naming the file, not std::bad_alloc.
TEST(Gltf, a_huge_accessor_count_is_an_input_error_not_an_allocation) {
    const auto path = temp_path("huge.gltf");
    player::write_gltf(player::make_default_head(), path);
    std::string text;
    {
        std::ifstream in(path);
        text.assign(std::istreambuf_iterator<char>(in), {});
    }
    // Every accessor claims 2e9 elements (the buffers stay as they are).
    for (std::size_t at = text.find("\"count\": "); at != std::string::npos;
         at = text.find("\"count\": ", at + 1)) {
        const std::size_t end = text.find_first_not_of("0123456789", at + 9);
        text.replace(at + 9, end - (at + 9), "2000000000");
    }
    std::ofstream(path) << text;
    const std::string msg = gltf_load_error(path);
    EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("2000000000 vertices in all"), std::string::npos) << msg;
    std::filesystem::remove(path);
}

// A 400-byte file whose four primitives share one accessor of 16M vertices without a buffer (read
// as zeros) made the player allocate 2.3 GB and take 73 s: the totals of a face are bounded from
// the accessors' counts, before anything is read.
TEST(Gltf, a_tiny_file_cannot_claim_millions_of_vertices) {
    const std::string map =
            R"("extras":{"mpeg4_feature_points":{"3.1":0,"3.3":0,"3.5":0,"3.6":1,"9.15":2,)"
            R"("2.2":3,"8.3":4,"8.4":5}})";
    const std::string zeros =
            R"({"asset":{"version":"2.0"},"accessors":[{"componentType":5126,"count":16777215,)"
            R"("type":"VEC3"}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}},)"
            R"({"attributes":{"POSITION":0}},{"attributes":{"POSITION":0}},)"
            R"({"attributes":{"POSITION":0}}],)" +
            map + "}]}";
    const auto t0 = std::chrono::steady_clock::now();
    try {
        (void)player::parse_gltf(zeros, "zeros.gltf");
        ADD_FAILURE() << "accepted 64M vertices";
    } catch (const fap::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("16777215 vertices in all, beyond the 1048576"),
                  std::string::npos)
                << e.what();
    }
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
}

// Found by fuzz_gltf: an attribute with fewer elements than POSITION was accepted (the renderer
// then read past its end), and a POSITION naming no accessor was read out of bounds.
TEST(Gltf, attributes_must_have_one_element_per_vertex_and_accessors_must_exist) {
    std::string json = player::format_gltf(head(), false);
    // The first accessor is POSITION's: one vertex fewer than NORMAL and the others have.
    const auto count = json.find("\"count\": ");
    ASSERT_NE(count, std::string::npos);
    const std::size_t end = json.find_first_not_of("0123456789", count + 9);
    const long n = std::stol(json.substr(count + 9, end - (count + 9)));
    json.replace(count + 9, end - (count + 9), std::to_string(n - 1));
    try {
        (void)player::parse_gltf(json, "short.gltf");
        ADD_FAILURE() << "a mesh with one vertex fewer than its normals was accepted";
    } catch (const fap::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("NORMAL: " + std::to_string(n) +
                                             " elements, expected one per vertex"),
                  std::string::npos)
                << e.what();
    }
    const std::string first = "\"POSITION\": 0";
    const auto position = json.find(first);
    ASSERT_NE(position, std::string::npos);
    json.replace(position, first.size(), "\"POSITION\": 99");
    try {
        (void)player::parse_gltf(json, "missing.gltf");
        ADD_FAILURE() << "POSITION naming no accessor was accepted";
    } catch (const fap::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("accessor 99 does not exist"), std::string::npos)
                << e.what();
    }
}

TEST(Gltf, a_file_without_the_feature_point_map_is_rejected_by_name) {
    FaceMesh m;
    m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    m.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
    m.indices = {0, 1, 2};
    m.parts.assign(3, Part::Skin);
    m.feature_vertex.fill(-1);
    const auto path = temp_path("nomap.glb");
    player::write_gltf(m, path);  // writes an empty map, then we strip it below
    // A map with only two points: the FAPU points are missing.
    m.feature_vertex[static_cast<std::size_t>(*fap::feature_point_index(fap::fp("3.5")))] = 0;
    m.feature_vertex[static_cast<std::size_t>(*fap::feature_point_index(fap::fp("3.6")))] = 1;
    player::write_gltf(m, path);
    try {
        (void)player::load_gltf(path);
        FAIL() << "expected an InputError";
    } catch (const fap::InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
        EXPECT_NE(msg.find("3.1"), std::string::npos) << msg;
        EXPECT_NE(msg.find("9.15"), std::string::npos) << msg;
    }
    std::filesystem::remove(path);
    // A glTF whose mesh has no extras at all.
    const auto plain = temp_path("plain.gltf");
    {
        std::ofstream out(plain);
        out << R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],)"
            << R"("bufferViews":[{"buffer":0,"byteLength":36}],"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],)"
            << R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
    }
    const std::string msg = gltf_load_error(plain);
    EXPECT_NE(msg.find(plain.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("mpeg4_feature_points"), std::string::npos) << msg;
    std::filesystem::remove(plain);
    EXPECT_THROW((void)player::load_gltf(temp_path("does_not_exist.glb")), fap::InputError);
}

TEST(Gltf, a_loaded_face_animates_like_the_default_head) {
    const auto path = temp_path("anim.glb");
    player::write_gltf(head(), path);
    const FaceMesh r = player::load_gltf(path);
    std::filesystem::remove(path);
    Deformer d(r);
    const auto f = frame_with({{3, 300}, {19, 400}, {53, 100}});
    std::vector<float> a(r.positions.size()), b(a.size()), na(a.size()), nb(a.size());
    d.apply(f, a, na);
    deformer().apply(f, b, nb);
    for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_NEAR(a[i], b[i], 1e-6) << i;
    }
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
