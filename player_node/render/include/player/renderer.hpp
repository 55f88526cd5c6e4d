// SPDX-License-Identifier: MIT
// Renderer: what the player's loop needs from a backend (OSMesa's OffscreenRenderer, NullRenderer).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>

#include "player/face_mesh.hpp"
#include "player/look.hpp"

namespace cv {
class Mat;
}

namespace player {

/// Draws one FaceMesh into a CPU image of a fixed size. Set the mesh once, then per frame
/// draw(positions, normals) and read_bgr(image). Contract errors (draw before set_mesh, buffers
/// of the wrong size) FAP_REQUIRE-fail in every backend.
class Renderer {
public:
    virtual ~Renderer() = default;
    Renderer() = default;
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    /// The static topology and the camera's framing; must come before draw(), replaces the mesh.
    virtual void set_mesh(const FaceMesh& mesh) = 0;
    /// Draws these triangles of the mesh instead of all of its own (a render level of detail,
    /// render_lod.hpp): `moving` every frame, `still` (whose vertices never move) as a backdrop a
    /// backend may draw once and reuse. Both empty draws the mesh's own again. Comes after
    /// set_mesh(), which resets it.
    virtual void set_draw_indices(std::span<const std::uint32_t> moving,
                                  std::span<const std::uint32_t> still) = 0;
    /// Binds a clone texture; spans must hold 2 and 1 values per vertex of the mesh.
    virtual void set_texture(const TextureBinding& texture) = 0;
    virtual void set_look(const Look& look) = 0;
    /// Draws positions/normals (3 floats per vertex each, the set_mesh vertex count).
    virtual void draw(std::span<const float> positions, std::span<const float> normals) = 0;
    /// The last image as top-down BGR (CV_8UC3, width() x height()), reusing `out`'s memory.
    virtual void read_bgr(cv::Mat& out) const = 0;

    [[nodiscard]] virtual int width() const = 0;
    [[nodiscard]] virtual int height() const = 0;
    /// The camera's focal length in pixels (a pinhole's f): what a tracker that reads these
    /// images as a camera's needs to know (tracker_node --focal); 0 for a backend without one.
    [[nodiscard]] virtual double focal_length_px() const = 0;

protected:
    // The contract every backend checks, with the same messages (FAP_REQUIRE).
    static void require_size(int width, int height, int msaa_samples);
    /// Positions, one part per vertex, whole triangles, detail and uvs empty or 2 per vertex.
    static void require_mesh(const FaceMesh& mesh);
    static void require_texture(std::size_t vertex_count, const TextureBinding& texture);
    static void require_draw_indices(std::size_t vertex_count,
                                     std::span<const std::uint32_t> indices);
    static void require_draw(std::size_t vertex_count, std::span<const float> positions,
                             std::span<const float> normals);
};

/// Makes a renderer of width x height pixels with `msaa` samples (0, 2, 4); the loop calls
/// it once offline and again in live mode whenever the grid of faces changes.
using RendererFactory = std::function<std::unique_ptr<Renderer>(int width, int height, int msaa)>;

}  // namespace player
