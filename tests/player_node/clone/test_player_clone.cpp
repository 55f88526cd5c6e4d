// SPDX-License-Identifier: MIT
// Clone mode: the head fitted to a photo, on a flat synthetic face.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <vector>

#include "fap/error.hpp"
#include "fap/fap_table.hpp"
#include "fap/texture_points.hpp"
#include "player/clone.hpp"
#include "player/deformer.hpp"
#include "player/head_model.hpp"
#include "player/offscreen_renderer.hpp"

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

// The neutral clone seen from the front is the photo: render it, map the render onto the photo
// by the similarity that takes its projected feature points onto the photo's, and the inner face
// correlates with the photo's (the previous clone, textured through a warp onto the generic
// head's shape and lit twice, gave 0.54 against its photo by dlib's landmarks).
TEST(Clone, the_neutral_clone_from_the_front_is_the_photo) {
    const cv::Mat photo = cv::imread(FAP_SHARED_DATA "/faces/astronaut.png", cv::IMREAD_COLOR);
    if (photo.empty()) {
        GTEST_SKIP() << "no " FAP_SHARED_DATA "/faces/astronaut.png";
    }
    const auto tp = fap::read_texture_points(FAP_TEST_DATA "/astronaut_points.json");
    const auto clone = player::make_clone(player::make_default_head(), photo, tp);
    player::OffscreenRenderer r(640, 480, 0);
    r.set_mesh(clone.head);
    r.set_texture(clone.texture.binding());
    player::Look look = player::default_look();
    player::apply_clone_tones(look, clone.texture);
    r.set_look(look);
    r.draw(clone.head.positions, clone.head.normals);
    cv::Mat render;
    r.read_bgr(render);
    std::vector<cv::Point2f> in_render, in_photo;
    for (const auto& info : fap::feature_points()) {
        const auto p = tp.points.get(info.id);
        const std::int32_t v = clone.head.vertex_of(info.id);
        if (p && v >= 0) {
            const auto u = 3 * static_cast<std::size_t>(v);
            const auto q = r.project({clone.head.positions[u], clone.head.positions[u + 1],
                                      clone.head.positions[u + 2]});
            in_render.emplace_back(q[0], q[1]);
            in_photo.emplace_back(static_cast<float>(p->x), static_cast<float>(p->y));
        }
    }
    // Least-squares similarity render -> photo: [a -b tx; b a ty].
    cv::Mat lhs(2 * static_cast<int>(in_render.size()), 4, CV_64F), rhs(lhs.rows, 1, CV_64F);
    for (int i = 0; i < static_cast<int>(in_render.size()); ++i) {
        const auto& p = in_render[static_cast<std::size_t>(i)];
        const auto& q = in_photo[static_cast<std::size_t>(i)];
        cv::Mat(cv::Matx14d(p.x, -p.y, 1, 0)).copyTo(lhs.row(2 * i));
        cv::Mat(cv::Matx14d(p.y, p.x, 0, 1)).copyTo(lhs.row(2 * i + 1));
        rhs.at<double>(2 * i) = q.x;
        rhs.at<double>(2 * i + 1) = q.y;
    }
    cv::Mat s;
    ASSERT_TRUE(cv::solve(lhs, rhs, s, cv::DECOMP_SVD));
    const cv::Mat fit = (cv::Mat_<double>(2, 3) << s.at<double>(0), -s.at<double>(1),
                         s.at<double>(2), s.at<double>(1), s.at<double>(0), s.at<double>(3));
    // The projected feature points land on the photo's (the head is fitted to them; points in
    // front of the pupils' plane move a little under the renderer's perspective).
    std::vector<cv::Point2f> mapped;
    cv::transform(in_render, mapped, fit);
    const fap::Vec3 l = tp.points.at(fap::fp("3.5")), rp = tp.points.at(fap::fp("3.6"));
    const double iod = std::hypot(l.x - rp.x, l.y - rp.y);
    for (std::size_t i = 0; i < mapped.size(); ++i) {
        EXPECT_LT(cv::norm(mapped[i] - in_photo[i]), 0.06 * iod) << i;
    }
    // The inner face, the feature points' hull, looks like the photo's.
    std::vector<cv::Point> hull;
    cv::convexHull(std::vector<cv::Point>(in_photo.begin(), in_photo.end()), hull);
    cv::Mat mask = cv::Mat::zeros(photo.size(), CV_8U);
    cv::fillConvexPoly(mask, hull, cv::Scalar(255));
    cv::Mat warped, a, b;
    cv::warpAffine(render, warped, fit, photo.size(), cv::INTER_AREA);
    cv::cvtColor(photo, a, cv::COLOR_BGR2GRAY);
    cv::cvtColor(warped, b, cv::COLOR_BGR2GRAY);
    cv::Mat ncc;
    const cv::Rect box = cv::boundingRect(hull);
    cv::matchTemplate(a(box), b(box), ncc, cv::TM_CCOEFF_NORMED, mask(box));
    EXPECT_GT(ncc.at<float>(0, 0), 0.9f);
    // Lit once: the skin's brightness is the photo's, not darkened by a second light.
    EXPECT_NEAR(cv::mean(b(box), mask(box))[0], cv::mean(a(box), mask(box))[0], 6.0);
}

// The shoulders raised to a photo's (the astronaut's by 5 cm) go up as a whole: raising only the
// rows under the neck folded them over the top ones into a flat shelf whose edge was a hard
// horizontal seam under the neck. Each column of the tube (build_shoulders: rows of 48 vertices
// from the top down) keeps descending, and the rows that were inside the neck stay inside it.
TEST(Clone, raised_shoulders_keep_their_rows_in_order) {
    const cv::Mat photo = cv::imread(FAP_SHARED_DATA "/faces/astronaut.png", cv::IMREAD_COLOR);
    if (photo.empty()) {
        GTEST_SKIP() << "no " FAP_SHARED_DATA "/faces/astronaut.png";
    }
    const player::FaceMesh generic = player::make_default_head();
    const auto clone = player::make_clone(
            generic, photo, fap::read_texture_points(FAP_TEST_DATA "/astronaut_points.json"));
    std::vector<float> y, generic_y;
    for (std::size_t v = 0; v < clone.head.vertex_count(); ++v) {
        if (clone.head.parts[v] == Part::Clothes) {
            y.push_back(clone.head.positions[3 * v + 1]);
            generic_y.push_back(generic.positions[3 * v + 1]);
        }
    }
    constexpr std::size_t kCols = 48;
    ASSERT_EQ(y.size() % kCols, 0u);
    ASSERT_GT(y.size(), 4 * kCols);
    EXPECT_GT(y[0], generic_y[0] + 0.02f) << "the tube's top ring did not go up with the shoulders";
    int folds = 0;
    for (std::size_t i = kCols; i < y.size(); ++i) {
        folds += y[i] >= y[i - kCols] ? 1 : 0;
    }
    EXPECT_EQ(folds, 0) << "rows of the shoulders fold over the ones above them";
}

TEST(Clone, rejects_too_few_points_and_a_wrong_photo_size) {
    const player::FaceMesh m = flat_face();
    auto tp = fap::parse_texture_points(kPoints, "k");
    EXPECT_THROW((void)player::make_clone(m, cv::Mat(50, 50, CV_8UC3), tp), fap::InputError);
    tp.points.clear(fap::fp("3.5"));
    EXPECT_THROW((void)player::make_clone(m, flat_face_photo(), tp), fap::InputError);
}

}  // namespace

namespace {

constexpr const char* kAstronaut = FAP_SHARED_DATA "/faces/astronaut.png";

/// The astronaut's clone on the built-in head; nullopt without the photo.
std::optional<player::Clone> astronaut_clone() {
    const cv::Mat photo = cv::imread(kAstronaut, cv::IMREAD_COLOR);
    if (photo.empty()) {
        return std::nullopt;
    }
    return player::make_clone(player::make_default_head(), photo,
                              fap::read_texture_points(FAP_TEST_DATA "/astronaut_points.json"));
}

}  // namespace

TEST(Clone, a_brow_fap_leaves_the_eye_corners_where_they_are) {
    // The canthi are tied to the skull: a raised or squeezed brow does not carry them. On a clone
    // the brows' regions reached the corners, and a tracker measuring the brows against the eye
    // corners read a dragged corner as a brow that had not moved.
    const auto fitted = astronaut_clone();
    if (!fitted) {
        GTEST_SKIP() << "no " << kAstronaut;
    }
    const player::Clone& clone = *fitted;
    const player::Deformer d(clone.head);
    const fap::FeaturePointSet n = d.deformed_feature_points(fap::FapFrame{});
    for (const int fap : {31, 32, 33, 34, 35, 36, 37, 38}) {
        fap::FapFrame f;
        f.set(fap, 400);
        const fap::FeaturePointSet s = d.deformed_feature_points(f);
        for (const char* corner : {"3.7", "3.8", "3.11", "3.12"}) {
            const fap::Vec3 a = s.at(fap::fp(corner)), b = n.at(fap::fp(corner));
            EXPECT_LT(std::hypot(a.x - b.x, a.y - b.y, a.z - b.z), 1e-7)
                    << "FAP " << fap << " moved " << corner;
        }
        const auto id = fap::parse_feature_point(fap::fap_info(fap).feature_point);
        ASSERT_TRUE(id);
        const fap::Vec3 a = s.at(*id), b = n.at(*id);
        EXPECT_GT(std::hypot(a.x - b.x, a.y - b.y, a.z - b.z), 0.3 * 400 * d.fapu().ens0 / 1024)
                << "FAP " << fap << " must still move its brow";
    }
}

// The warp moves the lids in the photo's plane while the eyeball moves whole: on the astronaut
// 8-9 skin vertices of each eye came to lie inside the eyeball's sphere (up to 1.7 mm, on franck
// 2 mm), and the iris turning towards a corner went behind them (franck's right eye turned
// inwards showed 65 % of its motion). No skin in front of an eyeball is nearer to its centre
// than the generic head's nearest.
TEST(Clone, a_turning_eyeball_stays_in_front_of_the_skin) {
    const auto fitted = astronaut_clone();
    if (!fitted) {
        GTEST_SKIP() << "no " << kAstronaut;
    }
    const player::Clone& clone = *fitted;
    const player::FaceMesh generic = player::make_default_head();
    // The nearest vertex in front of the eyeball's centre, over its radius.
    const auto clearance = [](const player::FaceMesh& m, bool left) {
        const auto eye = player::eyeball_sphere(m, left);
        EXPECT_TRUE(eye.has_value());
        double nearest = 1e9;
        for (std::size_t v = 0; eye && v < m.vertex_count(); ++v) {
            const Part p = m.parts[v];
            const double dx = m.positions[3 * v] - eye->centre.x,
                         dy = m.positions[3 * v + 1] - eye->centre.y,
                         dz = m.positions[3 * v + 2] - eye->centre.z;
            if (!player::is_eyeball(p, left) && p != Part::EyeSockets && dz > 0) {
                nearest = std::min(nearest, std::sqrt(dx * dx + dy * dy + dz * dz) / eye->radius);
            }
        }
        return nearest;
    };
    for (const bool left : {true, false}) {
        const double generic_clearance = clearance(generic, left);
        EXPECT_GT(generic_clearance, 1.0) << "the generic head's lids cut into its eyeball";
        EXPECT_GE(clearance(clone.head, left), generic_clearance - 1e-4)
                << (left ? "left" : "right");
    }
}

// The clone's eyeball shows the photo's iris and, around it, the photo's eye whites' tone: the
// photo past the iris is the sclera with the lids' shadows and the canthi, which turned with the
// eyeball (lid and lashes came into view under the real lids, and a tracker's inner eye-corner
// patch slid 13 px per unit of sin(gaze) with a glance on the clone loop).
TEST(Clone, the_eyeball_wears_the_photos_iris_and_its_eye_whites_tone) {
    const auto fitted = astronaut_clone();
    if (!fitted) {
        GTEST_SKIP() << "no " << kAstronaut;
    }
    const player::Clone& clone = *fitted;
    const player::FaceMesh& m = clone.head;
    for (const bool left : {true, false}) {
        const auto pupil = static_cast<std::size_t>(m.vertex_of(fap::fp(left ? "3.5" : "3.6")));
        const auto inner = static_cast<std::size_t>(m.vertex_of(fap::fp(left ? "3.11" : "3.8")));
        const double to_corner =
                std::hypot(m.positions[3 * inner] - m.positions[3 * pupil],
                           m.positions[3 * inner + 1] - m.positions[3 * pupil + 1]);
        int near = 0, far = 0;
        for (std::size_t v = 0; v < m.vertex_count(); ++v) {
            if (!player::is_eyeball(m.parts[v], left)) {
                continue;
            }
            const double d = std::hypot(m.positions[3 * v] - m.positions[3 * pupil],
                                        m.positions[3 * v + 1] - m.positions[3 * pupil + 1]);
            if (d < 0.1 * to_corner) {
                EXPECT_GT(clone.texture.weights[v], 0.9f) << "the iris is the photo's";
                ++near;
            } else if (d > 0.7 * to_corner && m.normals[3 * v + 2] > 0) {
                EXPECT_EQ(clone.texture.weights[v], 0.f) << "the photo's corner on the eyeball";
                ++far;
            }
        }
        EXPECT_GT(near, 0);
        EXPECT_GT(far, 0);
    }
    // The eye whites' tone is the photo's, brighter than its skin.
    const auto luma = [](const std::array<float, 3>& c) {
        return 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2];
    };
    EXPECT_GT(luma(clone.texture.sclera_rgb), luma(clone.texture.skin_rgb));
}

// A photo's eye corner nearer its pupil than the generic eye's (0.19 eye separations for the
// outer corner) is moved out to the generic's distance (a tracker's corner can lie inside the
// canthus on a soft photo, and a narrow opening cuts off an iris turned towards it); one further
// out widens the opening to the photo's eye.
TEST(Clone, an_eye_corner_only_widens_the_opening) {
    const cv::Mat photo = cv::imread(FAP_SHARED_DATA "/faces/astronaut.png", cv::IMREAD_COLOR);
    if (photo.empty()) {
        GTEST_SKIP() << "no " FAP_SHARED_DATA "/faces/astronaut.png";
    }
    fap::TexturePoints tp = fap::read_texture_points(FAP_TEST_DATA "/astronaut_points.json");
    const fap::Vec3 pupil = tp.points.at(fap::fp("3.5"));
    const double es = std::hypot(pupil.x - tp.points.at(fap::fp("3.6")).x,
                                 pupil.y - tp.points.at(fap::fp("3.6")).y);
    const auto corner_px = [&](double share) {
        tp.points.set(fap::fp("3.7"), {pupil.x + share * es, pupil.y, 0});
        const player::Clone c = player::make_clone(player::make_default_head(), photo, tp);
        const auto v = static_cast<std::size_t>(c.head.vertex_of(fap::fp("3.7")));
        const auto p = c.frame.to_photo(c.head.positions[3 * v], c.head.positions[3 * v + 1]);
        return std::hypot(p[0] - pupil.x, p[1] - pupil.y) / es;
    };
    EXPECT_NEAR(corner_px(0.30), 0.30, 0.01) << "the photo's wider eye";
    EXPECT_NEAR(corner_px(0.12), 0.194, 0.01) << "a corner inside the generic eye narrowed it";
}
