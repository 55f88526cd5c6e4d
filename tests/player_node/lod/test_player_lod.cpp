// SPDX-License-Identifier: MIT
// The render LOD: fewer triangles, the same pictures, whatever the FAPs do.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <vector>

#include "fap/texture_points.hpp"
#include "player/clone.hpp"
#include "player/deformer.hpp"
#include "player/head_model.hpp"
#include "player/offscreen_renderer.hpp"
#include "player/render_lod.hpp"

namespace {

using player::Part;

/// Faces that bend the skin where it bends most: jaw and lips, a wide smile, raised and
/// squeezed brows, puffed cheeks, a turned head with shut eyes, a nod with a thrust jaw.
std::vector<fap::FapFrame> expressive_frames() {
    std::vector<fap::FapFrame> f(6);
    f[0].set(3, 700), f[0].set(4, -200), f[0].set(5, -300);
    f[1].set(6, 300), f[1].set(7, 300), f[1].set(12, 200), f[1].set(13, 200), f[1].set(53, 300),
            f[1].set(54, 300);
    for (int fap = 31; fap <= 36; ++fap) {
        f[2].set(fap, 300);
    }
    f[2].set(37, 200), f[2].set(38, 200);
    f[3].set(39, 600), f[3].set(40, 600), f[3].set(3, 300);
    f[4].set(49, 30000), f[4].set(3, 400), f[4].set(19, 1000), f[4].set(20, 1000);
    f[5].set(48, -20000), f[5].set(16, 300), f[5].set(3, 200);
    return f;
}

struct Difference {
    int over_24 = 0;    ///< pixels whose gray level differs by more than 24
    double mean = 0.0;  ///< mean absolute gray difference
};

Difference difference(const cv::Mat& a, const cv::Mat& b) {
    cv::Mat d, gray;
    cv::absdiff(a, b, d);
    cv::cvtColor(d, gray, cv::COLOR_BGR2GRAY);
    return {cv::countNonZero(gray > 24), cv::mean(gray)[0]};
}

/// Renders every expressive frame with all triangles and with `lod` (with `texture` when given),
/// and checks that the two pictures agree: a few hundred pixels of 640x480 along the silhouette at
/// most.
void expect_same_pictures(const player::FaceMesh& head, const std::vector<std::uint32_t>& lod,
                          const player::TextureBinding* texture = nullptr) {
    const player::Deformer deformer(head);
    player::OffscreenRenderer full(640, 480), simplified(640, 480);
    full.set_mesh(head);
    simplified.set_mesh(head);
    simplified.set_draw_indices(lod, {});
    if (texture != nullptr) {
        full.set_texture(*texture);
        simplified.set_texture(*texture);
    }
    std::vector<float> pos(head.positions.size()), nrm(head.positions.size());
    cv::Mat a, b;
    const auto frames = expressive_frames();
    for (std::size_t i = 0; i < frames.size(); ++i) {
        deformer.apply(frames[i], pos, nrm);
        full.draw(pos, nrm);
        full.read_bgr(a);
        simplified.draw(pos, nrm);
        simplified.read_bgr(b);
        const Difference d = difference(a, b);
        EXPECT_LT(d.over_24, 400) << "frame " << i;
        EXPECT_LT(d.mean, 0.15) << "frame " << i;
    }
}

TEST(RenderLod, default_head_draws_a_quarter_fewer_triangles_and_the_same_faces) {
    const player::FaceMesh head = player::make_default_head();
    const player::Deformer deformer(head);
    player::RenderLodStats stats;
    const auto lod = player::render_lod_indices(head, deformer, {}, &stats);
    EXPECT_EQ(stats.triangles_before, head.triangle_count());
    EXPECT_EQ(stats.triangles_after, lod.size() / 3);
    EXPECT_LT(stats.triangles_after, head.triangle_count() * 4 / 5);
    EXPECT_GT(stats.removed_vertices, 1000u);
    // Deterministic, and every triangle of the parts it does not touch is still drawn.
    EXPECT_EQ(lod, player::render_lod_indices(head, deformer));
    const auto triangles_of = [&](const std::vector<std::uint32_t>& idx, Part part) {
        std::size_t n = 0;
        for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
            n += head.parts[idx[t]] == part ? 1 : 0;
        }
        return n;
    };
    for (const Part part : {Part::Lips, Part::UpperTeeth, Part::LeftIris, Part::UpperLeftLid}) {
        EXPECT_EQ(triangles_of(lod, part), triangles_of(head.indices, part))
                << player::part_name(part);
    }
    // Feature points on the skin stay vertices of the drawn mesh.
    const std::set<std::uint32_t> drawn(lod.begin(), lod.end());
    const std::set<std::uint32_t> all(head.indices.begin(), head.indices.end());
    for (const std::int32_t v : head.feature_vertex) {
        if (v >= 0 && all.count(static_cast<std::uint32_t>(v)) > 0) {
            EXPECT_TRUE(drawn.count(static_cast<std::uint32_t>(v)) > 0) << "vertex " << v;
        }
    }
    expect_same_pictures(head, lod);
}

TEST(RenderLod, still_triangles_are_those_nothing_moves) {
    const player::FaceMesh head = player::make_default_head();
    const player::Deformer deformer(head);
    const player::DrawLists lists = player::split_still(head, deformer, head.indices);
    EXPECT_EQ(lists.moving.size() + lists.still.size(), head.indices.size());
    // The shoulders (and the skin of the neck's foot), never a face part.
    std::size_t clothes = 0;
    for (std::size_t t = 0; t < head.indices.size(); t += 3) {
        clothes += head.parts[head.indices[t]] == Part::Clothes ? 1 : 0;
    }
    EXPECT_GE(lists.still.size() / 3, clothes);
    for (const std::uint32_t v : lists.still) {
        EXPECT_TRUE(head.parts[v] == Part::Clothes || head.parts[v] == Part::Skin) << v;
    }
    // Every head turn and expression leaves them where they are.
    std::vector<float> pos(head.positions.size()), nrm(head.positions.size());
    for (const fap::FapFrame& f : expressive_frames()) {
        deformer.apply(f, pos, nrm);
        for (const std::uint32_t v : lists.still) {
            for (std::size_t k = 0; k < 3; ++k) {
                ASSERT_EQ(pos[3 * v + k], head.positions[3 * v + k]);
            }
        }
    }
}

/// Renders the expressive frames with the still triangles as a backdrop and without (all drawn
/// every frame), `msaa` samples or `smooth` edges (each frame smooths only the box it changed).
void expect_backdrop_changes_nothing(const player::FaceMesh& head,
                                     const player::TextureBinding* texture, bool expect_backdrop,
                                     int msaa = 0, bool smooth = false) {
    const player::Deformer deformer(head);
    const player::DrawLists lists = player::split_still(head, deformer, head.indices);
    player::OffscreenRenderer every_frame(640, 480, msaa, smooth), backdrop(640, 480, msaa, smooth);
    every_frame.set_mesh(head);
    backdrop.set_mesh(head);
    backdrop.set_draw_indices(lists.moving, lists.still);
    if (texture != nullptr) {
        every_frame.set_texture(*texture);
        backdrop.set_texture(*texture);
    }
    std::vector<float> pos(head.positions.size()), nrm(head.positions.size());
    cv::Mat a, b;
    for (const fap::FapFrame& f : expressive_frames()) {
        deformer.apply(f, pos, nrm);
        every_frame.draw(pos, nrm);
        every_frame.read_bgr(a);
        backdrop.draw(pos, nrm);
        backdrop.read_bgr(b);
        EXPECT_EQ(backdrop.draws_still_once(), expect_backdrop);
        const Difference d = difference(a, b);
        EXPECT_EQ(d.over_24, 0);
        EXPECT_LT(d.mean, 0.01);
    }
    // A new look redraws the backdrop: its background shows at once.
    player::Look look = player::default_look();
    look.background = {1.f, 0.f, 0.f};
    backdrop.set_look(look);
    backdrop.draw(pos, nrm);
    backdrop.read_bgr(b);
    EXPECT_EQ(b.at<cv::Vec3b>(2, 2), cv::Vec3b(0, 0, 255));
}

/// The clone of the astronaut photo (shared data), or nullopt when the data is absent.
std::optional<player::Clone> astronaut_clone() {
    const cv::Mat photo = cv::imread(FAP_SHARED_DATA "/faces/astronaut.png", cv::IMREAD_COLOR);
    if (photo.empty()) {
        return std::nullopt;
    }
    return player::make_clone(player::make_default_head(), photo,
                              fap::read_texture_points(FAP_TEST_DATA "/astronaut_points.json"));
}

TEST(RenderLod, default_head_draws_its_few_shoulder_pixels_every_frame) {
    expect_backdrop_changes_nothing(player::make_default_head(), nullptr, false);
    expect_backdrop_changes_nothing(player::make_default_head(), nullptr, false, 0, true);
}

TEST(RenderLod, clone_draws_its_shoulders_once) {
    const std::optional<player::Clone> person = astronaut_clone();
    if (!person) {
        GTEST_SKIP() << "no " FAP_SHARED_DATA "/faces/astronaut.png";
    }
    const player::Clone& clone = *person;
    const player::TextureBinding binding = clone.texture.binding();
    expect_backdrop_changes_nothing(clone.head, &binding, true);
    expect_backdrop_changes_nothing(clone.head, &binding, true, 2);        // multisampled backdrop
    expect_backdrop_changes_nothing(clone.head, &binding, true, 0, true);  // smoothed edges
}

// A clone's LOD also keeps its photo: the UVs within half a texel and the weights, where the photo
// fades out to the part's tone, within 0.25; that holds more triangles than the shape alone does.
TEST(RenderLod, clone_keeps_its_photo_with_fewer_triangles) {
    const std::optional<player::Clone> person = astronaut_clone();
    if (!person) {
        GTEST_SKIP() << "no " FAP_SHARED_DATA "/faces/astronaut.png";
    }
    const player::Clone& clone = *person;
    const player::TextureBinding binding = clone.texture.binding();
    const player::Deformer deformer(clone.head);
    player::RenderLodOptions with_photo;
    with_photo.fields = player::photo_lod_fields(binding);
    player::RenderLodStats shape_only, kept;
    (void)player::render_lod_indices(clone.head, deformer, {}, &shape_only);
    const auto lod = player::render_lod_indices(clone.head, deformer, with_photo, &kept);
    EXPECT_LT(kept.triangles_after, clone.head.triangle_count() * 9 / 10);
    EXPECT_GT(kept.triangles_after, shape_only.triangles_after);
    expect_same_pictures(clone.head, lod, &binding);
    player::RenderLodOptions wrong = with_photo;
    wrong.fields[1].values = wrong.fields[1].values.first(10);
    EXPECT_THROW((void)player::render_lod_indices(clone.head, deformer, wrong), std::logic_error);
}

TEST(RenderLod, rejects_a_mismatched_deformer_and_bad_draw_indices) {
    const player::FaceMesh head = player::make_default_head();
    const player::Deformer other(head);
    player::FaceMesh fewer = head;
    fewer.positions.resize(fewer.positions.size() - 3);
    fewer.parts.pop_back();
    EXPECT_THROW((void)player::render_lod_indices(fewer, other), std::logic_error);
    player::OffscreenRenderer r(64, 48);
    r.set_mesh(head);
    const std::vector<std::uint32_t> bad{0, 1, static_cast<std::uint32_t>(head.vertex_count())};
    EXPECT_THROW(r.set_draw_indices(bad, {}), std::logic_error);
    EXPECT_THROW(r.set_draw_indices({}, bad), std::logic_error);
    const std::vector<std::uint32_t> partial{0, 1};
    EXPECT_THROW(r.set_draw_indices(partial, {}), std::logic_error);
    EXPECT_EQ(r.drawn_triangle_count(), head.triangle_count());
    const std::vector<std::uint32_t> one{0, 1, 2};
    r.set_draw_indices(one, {});
    EXPECT_EQ(r.drawn_triangle_count(), 1u);
    r.set_draw_indices({}, {});
    EXPECT_EQ(r.drawn_triangle_count(), head.triangle_count());
}

}  // namespace
