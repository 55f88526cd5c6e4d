// SPDX-License-Identifier: MIT
// The Renderer contract checks shared by every backend.
#include "player/renderer.hpp"

#include "fap/error.hpp"

namespace player {

void Renderer::require_size(int width, int height, int msaa_samples) {
    FAP_REQUIRE(width >= 16 && width <= 4096 && height >= 16 && height <= 4096,
                "renderer size must be 16..4096, got " << width << "x" << height);
    FAP_REQUIRE(msaa_samples == 0 || msaa_samples == 2 || msaa_samples == 4,
                "msaa_samples must be 0, 2 or 4 (llvmpipe's most), got " << msaa_samples);
}

void Renderer::require_mesh(const FaceMesh& mesh) {
    const std::size_t n = mesh.vertex_count();
    FAP_REQUIRE(n > 0 && mesh.parts.size() == n && mesh.indices.size() % 3 == 0,
                "mesh needs positions, one part per vertex and whole triangles; got "
                        << n << " vertices, " << mesh.parts.size() << " parts, "
                        << mesh.indices.size() << " indices");
    FAP_REQUIRE(mesh.detail.empty() || mesh.detail.size() == 2 * n,
                "detail must be empty or 2 per vertex, got " << mesh.detail.size());
    FAP_REQUIRE(mesh.uvs.empty() || mesh.uvs.size() == 2 * n,
                "uvs must be empty or 2 per vertex, got " << mesh.uvs.size());
    for (std::uint32_t i : mesh.indices) {
        FAP_REQUIRE(i < n, "index " << i << " out of range for " << n << " vertices");
    }
}

void Renderer::require_texture(std::size_t vertex_count, const TextureBinding& texture) {
    FAP_REQUIRE(vertex_count > 0, "call set_mesh() before set_texture()");
    FAP_REQUIRE(texture.bgr != nullptr && texture.width > 0 && texture.height > 0,
                "texture needs pixels, got " << texture.width << "x" << texture.height);
    FAP_REQUIRE(texture.uvs.size() == 2 * vertex_count && texture.weights.size() == vertex_count,
                "texture needs 2 uvs and 1 weight per vertex ("
                        << vertex_count << " vertices), got " << texture.uvs.size() << " and "
                        << texture.weights.size());
}

void Renderer::require_draw_indices(std::size_t vertex_count,
                                    std::span<const std::uint32_t> indices) {
    FAP_REQUIRE(vertex_count > 0, "call set_mesh() before set_draw_indices()");
    FAP_REQUIRE(indices.size() % 3 == 0,
                "draw indices must be whole triangles, got " << indices.size() << " indices");
    for (std::uint32_t i : indices) {
        FAP_REQUIRE(i < vertex_count,
                    "draw index " << i << " out of range for " << vertex_count << " vertices");
    }
}

void Renderer::require_draw(std::size_t vertex_count, std::span<const float> positions,
                            std::span<const float> normals) {
    FAP_REQUIRE(vertex_count > 0, "call set_mesh() before draw()");
    FAP_REQUIRE(positions.size() == 3 * vertex_count && normals.size() == 3 * vertex_count,
                "draw() needs 3 positions and 3 normals per vertex ("
                        << vertex_count << " vertices), got " << positions.size() << " and "
                        << normals.size());
}

}  // namespace player
