// SPDX-License-Identifier: MIT
// player_model: the default head (its feature points, mesh, FAPU and neutral face).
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
#include "player/head_model.hpp"

namespace {
using namespace player_test;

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

}  // namespace
