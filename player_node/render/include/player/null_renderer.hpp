// SPDX-License-Identifier: MIT
// NullRenderer: a Renderer that draws nothing, so the player's loop runs without OSMesa.
#pragma once

#include <cstddef>

#include "player/renderer.hpp"

namespace player {

/// Checks every call as a real backend does, counts the draws and returns blank images of its
/// size in the look's background colour: for tests of the player's loop.
class NullRenderer final : public Renderer {
public:
    /// Throws like OffscreenRenderer (FAP_REQUIRE) for sizes outside 16..4096 or msaa not 0/2/4.
    NullRenderer(int width, int height, int msaa_samples = 0);

    void set_mesh(const FaceMesh& mesh) override;
    void set_draw_indices(std::span<const std::uint32_t> moving,
                          std::span<const std::uint32_t> still) override;
    void set_texture(const TextureBinding& texture) override;
    void set_look(const Look& look) override;
    void draw(std::span<const float> positions, std::span<const float> normals) override;
    void read_bgr(cv::Mat& out) const override;

    [[nodiscard]] int width() const override { return width_; }
    [[nodiscard]] int height() const override { return height_; }
    [[nodiscard]] double focal_length_px() const override { return 0; }
    [[nodiscard]] int draws() const { return draws_; }
    [[nodiscard]] std::size_t vertex_count() const { return vertex_count_; }

private:
    int width_;
    int height_;
    std::size_t vertex_count_ = 0;
    int draws_ = 0;
    Look look_ = default_look();
};

}  // namespace player
