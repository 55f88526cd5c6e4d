// SPDX-License-Identifier: MIT
// OffscreenRenderer on a tiny synthetic face: framing, materials, depth order and clone textures.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "player/null_renderer.hpp"
#include "player/offscreen_renderer.hpp"
#include "render_test_util.hpp"

namespace {

using player::Part;

struct Env {
    Env() { setenv("MESA_SHADER_CACHE_DISABLE", "true", 1); }
};
const Env kEnv;

// A sphere "head" (radius 0.1) with a dark mouth quad at its front, a lip quad covering it and
// two white eye quads, each with a skin "lid" quad parked above it. Vertex ranges per part are
// returned so tests can move parts.
struct ToyFace {
    player::FaceMesh mesh;
    std::size_t lips_begin = 0, lips_end = 0;
    std::size_t lids_begin = 0, lids_end = 0;
};

void add_quad(player::FaceMesh& m, float x0, float y0, float x1, float y1, float z, Part part) {
    const auto base = static_cast<std::uint32_t>(m.vertex_count());
    for (auto [x, y] : {std::pair{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}) {
        m.positions.insert(m.positions.end(), {x, y, z});
        m.normals.insert(m.normals.end(), {0.f, 0.f, 1.f});
        m.parts.push_back(part);
    }
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

ToyFace make_toy_face() {
    ToyFace f;
    auto& m = f.mesh;
    m.feature_vertex.fill(-1);
    constexpr int kRings = 24, kSegs = 32;
    constexpr float kR = 0.1f;
    for (int i = 0; i <= kRings; ++i) {
        const float th = std::numbers::pi_v<float> * static_cast<float>(i) / kRings;
        for (int j = 0; j <= kSegs; ++j) {
            const float ph = 2.f * std::numbers::pi_v<float> * static_cast<float>(j) / kSegs;
            const float x = std::sin(th) * std::sin(ph), y = std::cos(th),
                        z = std::sin(th) * std::cos(ph);
            m.positions.insert(m.positions.end(), {kR * x, kR * y * 1.25f, kR * z});
            m.normals.insert(m.normals.end(), {x, y, z});
            m.parts.push_back(Part::Skin);
        }
    }
    for (int i = 0; i < kRings; ++i) {
        for (int j = 0; j < kSegs; ++j) {
            const auto a = static_cast<std::uint32_t>(i * (kSegs + 1) + j);
            const auto b = a + kSegs + 1;
            m.indices.insert(m.indices.end(), {a, b, a + 1, a + 1, b, b + 1});
        }
    }
    const float zf = kR + 0.004f;
    add_quad(m, -0.035f, -0.07f, 0.035f, -0.035f, zf, Part::MouthInside);
    f.lips_begin = m.vertex_count();
    add_quad(m, -0.035f, -0.07f, 0.035f, -0.035f, zf + 0.002f, Part::Lips);
    f.lips_end = m.vertex_count();
    add_quad(m, 0.02f, 0.01f, 0.05f, 0.035f, zf, Part::LeftEyeWhite);
    add_quad(m, -0.05f, 0.01f, -0.02f, 0.035f, zf, Part::RightEyeWhite);
    f.lids_begin = m.vertex_count();
    add_quad(m, 0.018f, 0.036f, 0.052f, 0.07f, zf + 0.002f, Part::UpperLeftLid);
    add_quad(m, -0.052f, 0.036f, -0.018f, 0.07f, zf + 0.002f, Part::UpperRightLid);
    f.lids_end = m.vertex_count();
    return f;
}

void shift_y(std::vector<float>& pos, std::size_t begin, std::size_t end, float dy) {
    for (std::size_t v = begin; v < end; ++v) {
        pos[3 * v + 1] += dy;
    }
}

cv::Mat render(player::OffscreenRenderer& r, const player::FaceMesh& m,
               const std::vector<float>& pos) {
    r.draw(pos, m.normals);
    cv::Mat bgr;
    r.read_bgr(bgr);
    return bgr;
}

TEST(OffscreenRenderer, frames_the_head_in_the_centre) {
    const ToyFace f = make_toy_face();
    player::OffscreenRenderer r(96, 96);
    r.set_mesh(f.mesh);
    const cv::Mat img = render(r, f.mesh, f.mesh.positions);
    const auto stats = render_test::skin_stats(img);
    ASSERT_GT(stats.count, 96 * 96 / 5) << "too few skin pixels";
    EXPECT_NEAR(stats.centroid.x, 48, 5);
    EXPECT_NEAR(stats.centroid.y, 48, 5);
    // The bounding box fills most of the height but leaves a margin.
    EXPECT_GT(stats.bbox.height, 96 * 0.7);
    EXPECT_LT(stats.bbox.height, 96);
    // Corners show the background.
    EXPECT_FALSE(render_test::is_skin(img.at<cv::Vec3b>(0, 0)));
}

// A pinhole maps a sideways step dx at view depth d to f dx / d pixels; two depths give d and f.
TEST(OffscreenRenderer, focal_length_is_the_one_its_projection_uses) {
    const ToyFace f = make_toy_face();
    for (const auto& [w, h] : {std::pair{96, 96}, std::pair{320, 240}}) {
        player::OffscreenRenderer r(w, h);
        r.set_mesh(f.mesh);
        constexpr float dx = 0.01f, dz = 0.05f;  // the camera looks down -z, level
        const auto step = [&r](float z) {
            return r.project({dx, 0.f, z})[0] - r.project({0.f, 0.f, z})[0];
        };
        const double near = step(dz), far = step(0.f);  // the nearer point moves more
        const double depth_far = dz / (1.0 - far / near);
        EXPECT_NEAR(far * depth_far / dx, r.focal_length_px(), 1e-3 * r.focal_length_px())
                << w << "x" << h;
    }
    EXPECT_EQ(player::NullRenderer(64, 64).focal_length_px(), 0);
}

TEST(OffscreenRenderer, rgba_and_bgr_are_top_down) {
    player::FaceMesh m;
    m.feature_vertex.fill(-1);
    add_quad(m, -1.f, 0.f, 1.f, 1.f, 0.f, Part::Skin);      // upper half only
    add_quad(m, -1.f, -1.f, 1.f, -0.99f, 0.f, Part::Hair);  // a sliver to frame the bottom
    player::OffscreenRenderer r(64, 64);
    r.set_mesh(m);
    cv::Mat bgr = render(r, m, m.positions);
    const auto rgba = r.read_rgba();
    ASSERT_EQ(rgba.size(), 64u * 64u * 4u);
    EXPECT_TRUE(render_test::is_skin(bgr.at<cv::Vec3b>(16, 32)));   // top row area: skin
    EXPECT_FALSE(render_test::is_skin(bgr.at<cv::Vec3b>(40, 32)));  // lower half: background
    for (const int row : {16, 40}) {
        const std::size_t at = static_cast<std::size_t>(row) * 64 + 32;
        const cv::Vec3b px(rgba[4 * at + 2], rgba[4 * at + 1], rgba[4 * at]);
        EXPECT_EQ(px, bgr.at<cv::Vec3b>(row, 32)) << "row " << row;
    }
}

TEST(OffscreenRenderer, opening_the_lips_darkens_the_mouth) {
    const ToyFace f = make_toy_face();
    player::OffscreenRenderer r(96, 96);
    r.set_mesh(f.mesh);
    std::vector<float> pos = f.mesh.positions;
    const cv::Mat closed = render(r, f.mesh, pos);
    shift_y(pos, f.lips_begin, f.lips_end, -0.05f);  // lips drop below the mouth opening
    const cv::Mat open = render(r, f.mesh, pos);
    const cv::Rect mouth = render_test::project_box(r, -0.03f, -0.065f, 0.03f, -0.04f, 0.1f);
    EXPECT_LT(render_test::mean_luma(open(mouth)), render_test::mean_luma(closed(mouth)) - 25);
    EXPECT_LT(render_test::mean_luma(open(mouth)), 60);
}

TEST(OffscreenRenderer, lowered_lids_hide_the_eye_whites) {
    const ToyFace f = make_toy_face();
    player::OffscreenRenderer r(128, 128);
    r.set_mesh(f.mesh);
    std::vector<float> pos = f.mesh.positions;
    const int open_white = render_test::count_eye_white(render(r, f.mesh, pos));
    EXPECT_GT(open_white, 60);
    shift_y(pos, f.lids_begin, f.lids_end, -0.03f);
    const int closed_white = render_test::count_eye_white(render(r, f.mesh, pos));
    EXPECT_LT(closed_white, open_white / 20);
}

TEST(OffscreenRenderer, texture_replaces_material_colour_by_weight) {
    const ToyFace f = make_toy_face();
    player::OffscreenRenderer r(64, 64);
    r.set_mesh(f.mesh);
    const cv::Mat green(8, 8, CV_8UC3, cv::Scalar(40, 200, 40));
    const std::size_t n = f.mesh.vertex_count();
    std::vector<float> uvs(2 * n, 0.5f);
    std::vector<float> w(n, 1.f);
    r.set_texture({green.data, 8, 8, uvs, w, std::nullopt});
    const cv::Mat img = render(r, f.mesh, f.mesh.positions);
    const cv::Vec3b c = img.at<cv::Vec3b>(32, 32);
    EXPECT_GT(c[1], c[2] + 40) << "centre should be green, got " << c;
    r.clear_texture();
    EXPECT_TRUE(render_test::is_skin(render(r, f.mesh, f.mesh.positions).at<cv::Vec3b>(32, 32)));
}

// Triangles the photo covers at every vertex, at some and at none are drawn by three variants of
// the textured program; together they must draw what the one that mixes by weight draws, which a
// renderer uses everywhere when no weight is exactly 0 or 1.
TEST(OffscreenRenderer, each_photo_cover_draws_what_mixing_by_weight_draws) {
    const ToyFace f = make_toy_face();
    const std::size_t n = f.mesh.vertex_count();
    cv::Mat photo(32, 32, CV_8UC3);
    for (int y = 0; y < photo.rows; ++y) {
        for (int x = 0; x < photo.cols; ++x) {
            photo.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<std::uint8_t>(40 + 6 * x), 60,
                                                  static_cast<std::uint8_t>(220 - 5 * y));
        }
    }
    std::vector<float> uvs(2 * n), weights(n), blended(n);
    std::array<int, 3> covers{};  // vertices of weight 1, between, 0
    for (std::size_t v = 0; v < n; ++v) {
        const float x = f.mesh.positions[3 * v], y = f.mesh.positions[3 * v + 1];
        uvs[2 * v] = 0.5f + 4.f * x;
        uvs[2 * v + 1] = 0.5f - 4.f * y;
        weights[v] = std::clamp(0.5f - x / 0.04f, 0.f, 1.f);
        blended[v] = std::clamp(weights[v], 1e-6f, 1.f - 1e-6f);
        ++covers[weights[v] >= 1.f ? 0 : weights[v] <= 0.f ? 2 : 1];
    }
    ASSERT_GT(covers[0], 20);
    ASSERT_GT(covers[1], 20);
    ASSERT_GT(covers[2], 20);
    const auto draw = [&](const std::vector<float>& w) {
        player::OffscreenRenderer r(128, 128);
        r.set_mesh(f.mesh);
        r.set_texture({photo.data, photo.cols, photo.rows, uvs, w, std::nullopt});
        return render(r, f.mesh, f.mesh.positions);
    };
    const cv::Mat by_cover = draw(weights), mixed = draw(blended);
    cv::Mat diff;
    cv::absdiff(by_cover, mixed, diff);
    double worst = 0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
    EXPECT_LE(worst, 1.0) << "grey levels between the two pictures";
    // The picture shows the photo on the left and the material on the right.
    EXPECT_FALSE(render_test::is_skin(by_cover.at<cv::Vec3b>(64, 40)));
    EXPECT_TRUE(render_test::is_skin(by_cover.at<cv::Vec3b>(64, 88)));
}

// The photo is sampled bilinearly from one level, the one nearest a texel a pixel: a photo of fine
// detail far larger than the picture must come out as its average, not as aliasing.
TEST(OffscreenRenderer, a_photo_larger_than_the_picture_is_sampled_from_a_smaller_level) {
    const ToyFace f = make_toy_face();
    const std::size_t n = f.mesh.vertex_count();
    std::vector<float> uvs(2 * n), weights(n, 1.f);
    for (std::size_t v = 0; v < n; ++v) {  // the sphere's front spans 0.8 of the photo
        uvs[2 * v] = 0.5f + 4.f * f.mesh.positions[3 * v];
        uvs[2 * v + 1] = 0.5f - 4.f * f.mesh.positions[3 * v + 1];
    }
    const auto draw = [&](int photo_size, int* level) {
        cv::Mat checker(photo_size, photo_size, CV_8UC3);
        for (int y = 0; y < photo_size; ++y) {
            for (int x = 0; x < photo_size; ++x) {
                const auto grey = static_cast<std::uint8_t>((x + y) % 2 == 0 ? 40 : 220);
                checker.at<cv::Vec3b>(y, x) = cv::Vec3b(grey, grey, grey);
            }
        }
        player::OffscreenRenderer r(128, 128);
        r.set_mesh(f.mesh);
        r.set_texture({checker.data, photo_size, photo_size, uvs, weights, std::nullopt});
        *level = r.photo_level();
        return render(r, f.mesh, f.mesh.positions);
    };
    int level = -1;
    // 410 texels across the sphere's 46-pixel radius: 4.5 texels a pixel, level 2.
    const cv::Mat big = draw(512, &level);
    EXPECT_EQ(level, 2);
    cv::Mat grey;
    cv::cvtColor(big(cv::Rect(54, 54, 20, 20)), grey, cv::COLOR_BGR2GRAY);
    cv::Scalar mean, spread;
    cv::meanStdDev(grey, mean, spread);
    EXPECT_LT(spread[0], 8.0) << "grey levels of spread where the checker should average out";
    EXPECT_GT(mean[0], 90.0);
    EXPECT_LT(mean[0], 190.0);
    draw(64, &level);  // 0.56 texels a pixel: its own level
    EXPECT_EQ(level, 0);
}

// Without msaa a frame restores from the backdrop and reads back only the box the moving
// triangles cover, now and the frame before: a part that jumps across the picture leaves nothing
// behind, and the pictures are those of drawing everything every frame.
TEST(OffscreenRenderer, a_moving_part_leaves_no_trail_on_the_backdrop) {
    player::FaceMesh m;
    m.feature_vertex.fill(-1);
    add_quad(m, -1.f, -1.f, 1.f, 0.f, 0.f, Part::Clothes);    // still: the lower half
    add_quad(m, -0.9f, 0.3f, -0.6f, 0.6f, 0.1f, Part::Skin);  // moving, starts upper left
    add_quad(m, -1.f, 0.99f, 1.f, 1.f, 0.f, Part::Hair);      // a still sliver framing the top
    const std::vector<std::uint32_t> still = {0, 1, 2, 0, 2, 3, 8, 9, 10, 8, 10, 11};
    const std::vector<std::uint32_t> moving = {4, 5, 6, 4, 6, 7};
    player::OffscreenRenderer backdrop(96, 96), every_frame(96, 96);
    backdrop.set_mesh(m);
    every_frame.set_mesh(m);
    backdrop.set_draw_indices(moving, still);
    std::vector<float> pos = m.positions;
    for (const float dx : {0.f, 1.4f, 0.7f, 0.f}) {  // right, back halfway, home
        for (std::size_t v = 4; v < 8; ++v) {
            pos[3 * v] = m.positions[3 * v] + dx;
        }
        const cv::Mat a = render(backdrop, m, pos), b = render(every_frame, m, pos);
        ASSERT_TRUE(backdrop.draws_still_once());
        cv::Mat diff;
        cv::absdiff(a, b, diff);
        double worst = 0;
        cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
        EXPECT_LE(worst, 2.0) << "grey levels off with the part moved by " << dx;
    }
}

// Detail fields paint hair where they exceed 0.5, interpolated per pixel: a slanted border
// given only at the sphere's (horizontal) ring vertices comes out as a straight slanted line.
TEST(OffscreenRenderer, detail_field_paints_a_smooth_hair_border) {
    ToyFace f = make_toy_face();
    auto& m = f.mesh;
    constexpr float kSlope = 0.3f, kOffset = -0.02f;
    m.detail.assign(2 * m.vertex_count(), -1.f);
    for (std::size_t v = 0; v < f.lips_begin - 4; ++v) {  // the sphere, not the quads
        const float x = m.positions[3 * v], y = m.positions[3 * v + 1];
        m.detail[2 * v] = std::clamp(0.5f + (y - kSlope * x - kOffset) / 0.01f, -1.f, 2.f);
    }
    player::OffscreenRenderer r(128, 128);
    r.set_mesh(m);
    const cv::Mat img = render(r, m, m.positions);
    // Lit hair is dark brown, lit skin light: the mean channel separates them.
    const auto light = [&img](int row, int col) {
        const cv::Vec3b c = img.at<cv::Vec3b>(row, col);
        return (c[0] + c[1] + c[2]) / 3 > 110;
    };
    int checked = 0;
    for (float x = -0.07f; x <= 0.07f; x += 0.0025f) {
        if (std::abs(x) > 0.012f && std::abs(x) < 0.056f) {
            continue;  // the eye and lid quads
        }
        const float y_border = kSlope * x + kOffset;
        const float z = std::sqrt(std::max(0.f, 0.01f - x * x - y_border * y_border / 1.5625f));
        const auto top = r.project({x, 0.06f, z});
        const auto expect = r.project({x, y_border, z});
        const int col = static_cast<int>(expect[0]);
        int first_skin = -1;
        for (int row = static_cast<int>(top[1]); row < img.rows; ++row) {
            if (light(row, col)) {
                first_skin = row;
                break;
            }
        }
        ASSERT_GE(first_skin, 0) << "no skin below the hair at x=" << x;
        EXPECT_NEAR(first_skin, expect[1], 1.5) << "x=" << x;
        EXPECT_FALSE(light(first_skin - 3, col)) << "x=" << x;
        EXPECT_TRUE(render_test::is_skin(img.at<cv::Vec3b>(first_skin + 3, col))) << "x=" << x;
        ++checked;
    }
    EXPECT_GT(checked, 15);
}

TEST(OffscreenRenderer, msaa_renders_the_same_picture) {
    const ToyFace f = make_toy_face();
    player::OffscreenRenderer plain(96, 96, 0);
    player::OffscreenRenderer aa(96, 96, 4);
    plain.set_mesh(f.mesh);
    aa.set_mesh(f.mesh);
    const cv::Mat a = render(plain, f.mesh, f.mesh.positions);
    const cv::Mat b = render(aa, f.mesh, f.mesh.positions);
    cv::Mat diff;
    cv::absdiff(a, b, diff);
    EXPECT_LT(cv::mean(diff)[0], 4.0);  // the same picture...
    // ...with smoothed silhouettes: MSAA changes pixels, and only where the plain image has an
    // edge (a renderer that ignored the sample count would give a == b and fail here).
    cv::Mat gray_a;
    cv::cvtColor(a, gray_a, cv::COLOR_BGR2GRAY);
    cv::Mat edges;
    cv::morphologyEx(gray_a, edges, cv::MORPH_GRADIENT, cv::Mat());
    cv::Mat near_edge = edges > 24;
    cv::dilate(near_edge, near_edge, cv::Mat());
    cv::Mat changed;
    cv::cvtColor(diff, changed, cv::COLOR_BGR2GRAY);
    changed = changed > 8;
    const int n_changed = cv::countNonZero(changed);
    const int n_changed_on_edges = cv::countNonZero(changed & near_edge);
    EXPECT_GT(n_changed, 40) << "MSAA left every pixel as it was";
    EXPECT_GT(n_changed_on_edges, 0.9 * n_changed) << "MSAA changed pixels away from edges";
}

// The edge smoothing of an aliased picture (player_node's --msaa 0): the silhouette's stair
// steps are blended where 4x MSAA blends them, and a photo's own high-contrast detail on the
// surface (no depth jump) is left as it is.
TEST(OffscreenRenderer, edge_smoothing_softens_silhouettes_and_keeps_the_photo_sharp) {
    const ToyFace f = make_toy_face();
    const std::size_t n = f.mesh.vertex_count();
    std::vector<float> uvs(2 * n), weights(n, 0.f);
    for (std::size_t v = 0; v < n; ++v) {  // a checker of 4-pixel squares on the forehead
        uvs[2 * v] = 0.5f + 4.f * f.mesh.positions[3 * v];
        uvs[2 * v + 1] = 0.5f - 4.f * f.mesh.positions[3 * v + 1];
        weights[v] = f.mesh.parts[v] == Part::Skin && f.mesh.positions[3 * v + 1] > 0.04f &&
                                     f.mesh.positions[3 * v + 2] > 0.05f
                             ? 1.f
                             : 0.f;
    }
    cv::Mat checker(64, 64, CV_8UC3);
    for (int y = 0; y < 64; ++y) {
        for (int x = 0; x < 64; ++x) {
            const auto grey = static_cast<std::uint8_t>((x / 4 + y / 4) % 2 == 0 ? 30 : 230);
            checker.at<cv::Vec3b>(y, x) = cv::Vec3b(grey, grey, grey);
        }
    }
    const auto draw = [&](int msaa, bool smooth) {
        player::OffscreenRenderer r(96, 96, msaa, smooth);
        r.set_mesh(f.mesh);
        r.set_texture({checker.data, 64, 64, uvs, weights, std::nullopt});
        return render(r, f.mesh, f.mesh.positions);
    };
    const cv::Mat plain = draw(0, false), smooth = draw(0, true), msaa = draw(4, false);
    cv::Mat changed, by_msaa;
    cv::absdiff(plain, smooth, changed);
    cv::cvtColor(changed, changed, cv::COLOR_BGR2GRAY);
    cv::absdiff(plain, msaa, by_msaa);
    cv::cvtColor(by_msaa, by_msaa, cv::COLOR_BGR2GRAY);
    // The head's outline against the background: the sphere's silhouette ring.
    cv::Mat silhouette(96, 96, CV_8U, cv::Scalar(0));
    cv::Mat gray;
    cv::cvtColor(plain, gray, cv::COLOR_BGR2GRAY);
    const cv::Vec3b bg = plain.at<cv::Vec3b>(0, 0);
    cv::Mat head_mask;
    cv::inRange(plain, bg, bg, head_mask);
    cv::morphologyEx(head_mask, silhouette, cv::MORPH_GRADIENT, cv::Mat());
    // Where 4x MSAA changes the outline, the smoothing changes it too (in a wider band: a 3x3
    // Gaussian, not the pixels' coverage).
    const int msaa_on_outline = cv::countNonZero((by_msaa > 8) & silhouette);
    const int both_on_outline = cv::countNonZero((by_msaa > 8) & (changed > 8) & silhouette);
    EXPECT_GT(msaa_on_outline, 40);
    EXPECT_GT(both_on_outline, 0.8 * msaa_on_outline) << "the silhouette was left aliased";
    // The checker's squares: contrast 200, but one surface.
    const cv::Rect forehead(44, 22, 8, 8);  // between the lid quads (their edges are a jump)
    EXPECT_LT(cv::countNonZero(changed(forehead) > 2), 3)
            << "the photo's detail was blurred:\n"
            << cv::format(changed(forehead), cv::Formatter::FMT_NUMPY);
    cv::Mat forehead_gray;
    cv::cvtColor(plain(forehead), forehead_gray, cv::COLOR_BGR2GRAY);
    double lo = 0, hi = 0;
    cv::minMaxLoc(forehead_gray, &lo, &hi);
    EXPECT_GT(hi - lo, 100) << "the checker is not where the test looks";
    EXPECT_THROW(player::OffscreenRenderer(32, 32, 4, true), std::logic_error);
}

TEST(OffscreenRenderer, rejects_bad_sizes_and_mismatched_buffers) {
    EXPECT_THROW(player::OffscreenRenderer(8, 64), std::logic_error);
    EXPECT_THROW(player::OffscreenRenderer(64, 64, 3), std::logic_error);
    const ToyFace f = make_toy_face();
    player::OffscreenRenderer r(32, 32);
    EXPECT_THROW(r.draw(f.mesh.positions, f.mesh.normals), std::logic_error);  // no mesh yet
    r.set_mesh(f.mesh);
    std::vector<float> short_pos(f.mesh.positions.begin(), f.mesh.positions.end() - 3);
    EXPECT_THROW(r.draw(short_pos, f.mesh.normals), std::logic_error);
}

}  // namespace
