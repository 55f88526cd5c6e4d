// SPDX-License-Identifier: MIT
// NullRenderer: the Renderer contract without pixels.
#include "player/null_renderer.hpp"

#include <opencv2/core.hpp>

namespace player {

NullRenderer::NullRenderer(int width, int height, int msaa_samples)
    : width_(width), height_(height) {
    require_size(width, height, msaa_samples);
}

void NullRenderer::set_mesh(const FaceMesh& mesh) {
    require_mesh(mesh);
    vertex_count_ = mesh.vertex_count();
}

void NullRenderer::set_draw_indices(std::span<const std::uint32_t> moving,
                                    std::span<const std::uint32_t> still) {
    require_draw_indices(vertex_count_, moving);
    require_draw_indices(vertex_count_, still);
}

void NullRenderer::set_texture(const TextureBinding& texture) {
    require_texture(vertex_count_, texture);
}

void NullRenderer::set_look(const Look& look) { look_ = look; }

void NullRenderer::draw(std::span<const float> positions, std::span<const float> normals) {
    require_draw(vertex_count_, positions, normals);
    ++draws_;
}

void NullRenderer::read_bgr(cv::Mat& out) const {
    out.create(height_, width_, CV_8UC3);
    const auto& bg = look_.background;
    out.setTo(cv::Scalar(255.0 * bg[2], 255.0 * bg[1], 255.0 * bg[0]));
}

}  // namespace player
