// SPDX-License-Identifier: MIT
// Clone texture: the photo warp on a flat synthetic face.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "fap/error.hpp"
#include "fap/texture_points.hpp"
#include "player/clone_texture.hpp"

namespace {

using player::Part;

constexpr const char* kPoints = R"({"image": "p.png", "width": 200, "height": 100,
  "points": {"3.5": [120, 40], "3.6": [80, 40], "8.3": [115, 75], "8.4": [85, 75],
             "9.3": [100, 58], "2.1": [100, 95], "4.1": [110, 28], "4.2": [90, 28]}})";

// A flat 1x1 "face" grid whose feature vertices sit where kPoints' photo points are, scaled.
player::FaceMesh flat_face() {
    player::FaceMesh m;
    constexpr int kN = 21;
    for (int i = 0; i < kN; ++i) {
        for (int j = 0; j < kN; ++j) {
            const float x = -0.5f + static_cast<float>(j) / (kN - 1);
            const float y = 0.5f - static_cast<float>(i) / (kN - 1);
            m.positions.insert(m.positions.end(), {x, y, 0.f});
            m.normals.insert(m.normals.end(), {0.f, 0.f, 1.f});
            m.parts.push_back(Part::Skin);
        }
    }
    for (int i = 0; i + 1 < kN; ++i) {
        for (int j = 0; j + 1 < kN; ++j) {
            const auto a = static_cast<std::uint32_t>(i * kN + j);
            m.indices.insert(m.indices.end(), {a, a + kN, a + 1, a + 1, a + kN, a + kN + 1});
        }
    }
    m.feature_vertex.fill(-1);
    // Photo point (px, py) in a 200x100 image <-> model (x, y) = ((px-100)/100, (50-py)/100):
    // the exact map is affine, so the spline must reproduce it.
    auto nearest = [&](double px, double py) {
        const double x = (px - 100) / 100, y = (50 - py) / 100;
        const int j = static_cast<int>(std::lround((x + 0.5) * (kN - 1)));
        const int i = static_cast<int>(std::lround((0.5 - y) * (kN - 1)));
        return i * kN + j;
    };
    const auto tp = fap::parse_texture_points(kPoints, "k");
    for (const auto& info : fap::feature_points()) {
        if (const auto p = tp.points.get(info.id)) {
            m.feature_vertex[static_cast<std::size_t>(*fap::feature_point_index(info.id))] =
                    nearest(p->x, p->y);
        }
    }
    return m;
}

TEST(CloneTexture, warp_maps_feature_vertices_onto_their_photo_points) {
    const player::FaceMesh m = flat_face();
    // Snap the photo points onto the grid so the correspondence is exact.
    fap::TexturePoints tp = fap::parse_texture_points(kPoints, "k");
    for (const auto& info : fap::feature_points()) {
        const auto v =
                m.feature_vertex[static_cast<std::size_t>(*fap::feature_point_index(info.id))];
        if (v >= 0) {
            const float x = m.positions[3 * static_cast<std::size_t>(v)];
            const float y = m.positions[3 * static_cast<std::size_t>(v) + 1];
            tp.points.set(info.id, {x * 100.0 + 100.0, 50.0 - y * 100.0, 0});
        }
    }
    const cv::Mat photo(100, 200, CV_8UC3, cv::Scalar(60, 120, 200));
    const auto ct = player::make_clone_texture(m, photo, tp);
    EXPECT_EQ(ct.matched_points, 8);
    ASSERT_EQ(ct.uvs.size(), 2 * m.vertex_count());
    // Affine ground truth is reproduced everywhere, not only at the points.
    for (std::size_t v = 0; v < m.vertex_count(); v += 37) {
        const double px = m.positions[3 * v] * 100.0 + 100.0;
        const double py = 50.0 - m.positions[3 * v + 1] * 100.0;
        EXPECT_NEAR(ct.uvs[2 * v] * 200.0, px, 0.05) << "vertex " << v;
        EXPECT_NEAR(ct.uvs[2 * v + 1] * 100.0, py, 0.05) << "vertex " << v;
    }
    // The nose (inside the hull) is textured; the grid's corner (far outside) is not.
    const auto nose = static_cast<std::size_t>(
            m.feature_vertex[static_cast<std::size_t>(*fap::feature_point_index(fap::fp("9.3")))]);
    EXPECT_GT(ct.weights[nose], 0.99f);
    EXPECT_EQ(ct.weights[0], 0.f);
    // Skin tone is the photo's colour (BGR 60,120,200 -> RGB).
    EXPECT_NEAR(ct.skin_rgb[0], 200 / 255.f, 1e-3);
    EXPECT_NEAR(ct.skin_rgb[2], 60 / 255.f, 1e-3);
}

TEST(CloneTexture, rejects_too_few_points_and_a_wrong_photo_size) {
    const player::FaceMesh m = flat_face();
    auto tp = fap::parse_texture_points(kPoints, "k");
    EXPECT_THROW((void)player::make_clone_texture(m, cv::Mat(50, 50, CV_8UC3), tp),
                 fap::InputError);
    tp.points.clear(fap::fp("3.5"));
    EXPECT_THROW((void)player::make_clone_texture(m, cv::Mat(100, 200, CV_8UC3), tp),
                 fap::InputError);
}

}  // namespace
