// SPDX-License-Identifier: MIT
// Clone mode: the head fitted to a photo, on a flat synthetic face.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "fap/error.hpp"
#include "fap/texture_points.hpp"
#include "player/clone.hpp"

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

/// The photo of the flat face: a skin-coloured head on a blue-gray background.
cv::Mat flat_face_photo() {
    cv::Mat photo(100, 200, CV_8UC3, cv::Scalar(150, 110, 90));
    cv::ellipse(photo, cv::Point(100, 55), cv::Size(34, 44), 0, 0, 360, cv::Scalar(60, 120, 200),
                cv::FILLED);
    return photo;
}

TEST(Clone, the_fitted_head_projects_its_feature_points_onto_the_photos) {
    const player::FaceMesh m = flat_face();
    // The photo's face is the grid's, but wider mouth, higher brows and a lower chin: the fit
    // must move those vertices, and the similarity alone cannot.
    fap::TexturePoints tp = fap::parse_texture_points(kPoints, "k");
    tp.points.set(fap::fp("8.3"), {119, 76, 0});
    tp.points.set(fap::fp("8.4"), {81, 76, 0});
    tp.points.set(fap::fp("4.1"), {110, 24, 0});
    tp.points.set(fap::fp("4.2"), {90, 24, 0});
    tp.points.set(fap::fp("2.1"), {100, 98, 0});
    const auto clone = player::make_clone(m, flat_face_photo(), tp);
    EXPECT_EQ(clone.texture.matched_points, 8);
    ASSERT_EQ(clone.texture.uvs.size(), 2 * m.vertex_count());
    for (const auto& info : fap::feature_points()) {
        const auto photo = tp.points.get(info.id);
        const std::int32_t v = clone.head.vertex_of(info.id);
        if (!photo || v < 0) {
            continue;
        }
        const auto u = static_cast<std::size_t>(v);
        const auto px =
                clone.frame.to_photo(clone.head.positions[3 * u], clone.head.positions[3 * u + 1]);
        EXPECT_NEAR(px[0], photo->x, 0.5) << info.id.str();
        EXPECT_NEAR(px[1], photo->y, 0.5) << info.id.str();
        // Its UV is where it lies on the photo: the neutral head from the front is the photo.
        EXPECT_NEAR(clone.texture.uvs[2 * u] * 200.0, photo->x, 0.5) << info.id.str();
        EXPECT_NEAR(clone.texture.uvs[2 * u + 1] * 100.0, photo->y, 0.5) << info.id.str();
    }
    // Inside the person the photo shows; on the background it does not.
    const auto nose = static_cast<std::size_t>(clone.head.vertex_of(fap::fp("9.3")));
    EXPECT_GT(clone.texture.weights[nose], 0.99f);
    EXPECT_EQ(clone.texture.weights[0], 0.f);  // the grid's top-left corner
    // Skin tone is the face's colour (BGR 60,120,200 -> RGB).
    EXPECT_NEAR(clone.texture.skin_rgb[0], 200 / 255.f, 1e-3);
    EXPECT_NEAR(clone.texture.skin_rgb[2], 60 / 255.f, 1e-3);
}

TEST(Clone, rejects_too_few_points_and_a_wrong_photo_size) {
    const player::FaceMesh m = flat_face();
    auto tp = fap::parse_texture_points(kPoints, "k");
    EXPECT_THROW((void)player::make_clone(m, cv::Mat(50, 50, CV_8UC3), tp), fap::InputError);
    tp.points.clear(fap::fp("3.5"));
    EXPECT_THROW((void)player::make_clone(m, flat_face_photo(), tp), fap::InputError);
}

}  // namespace
