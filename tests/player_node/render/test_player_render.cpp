// SPDX-License-Identifier: MIT
// player_render: the Renderer contract as NullRenderer checks it, without pixels or OSMesa.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "fap/error.hpp"
#include "player/head_model.hpp"
#include "player/look.hpp"
#include "player/null_renderer.hpp"

namespace {
TEST(NullRenderer, checks_the_renderer_contract) {
    EXPECT_THROW(player::NullRenderer(8, 64), std::logic_error);
    EXPECT_THROW(player::NullRenderer(64, 64, 3), std::logic_error);
    player::NullRenderer r(32, 24);
    const player::FaceMesh head = player::make_default_head();
    EXPECT_THROW(r.draw(head.positions, head.positions), std::logic_error);  // no mesh yet
    r.set_mesh(head);
    const std::vector<float> short_pos(head.positions.begin(), head.positions.end() - 3);
    EXPECT_THROW(r.draw(short_pos, head.positions), std::logic_error);
    const std::vector<float> uvs(2 * head.vertex_count()), weights(head.vertex_count() - 1);
    const std::uint8_t pixel[3] = {1, 2, 3};
    EXPECT_THROW(r.set_texture({pixel, 1, 1, uvs, weights, std::nullopt}), std::logic_error);
    const std::vector<std::uint32_t> outside{0, 1, static_cast<std::uint32_t>(head.vertex_count())};
    EXPECT_THROW(r.set_draw_indices(outside, {}), std::logic_error);
    EXPECT_THROW(r.set_draw_indices({}, outside), std::logic_error);
    r.draw(head.positions, head.positions);
    EXPECT_EQ(r.draws(), 1);
}

TEST(NullRenderer, returns_blank_frames_of_its_size_in_the_background_colour) {
    player::NullRenderer r(40, 30);
    player::Look look = player::default_look();
    look.background = {1.f, 0.2f, 0.f};
    r.set_look(look);
    cv::Mat out;
    r.read_bgr(out);
    ASSERT_EQ(out.type(), CV_8UC3);
    EXPECT_EQ(out.cols, 40);
    EXPECT_EQ(out.rows, 30);
    cv::Mat diff;
    cv::absdiff(out, cv::Scalar(0, 51, 255), diff);  // BGR of the sRGB background
    EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0);
}

}  // namespace
