// SPDX-License-Identifier: MIT
// OffscreenRenderer: draws a deformed FaceMesh headless (OSMesa, GL 3.3 core) into a CPU buffer.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "player/face_mesh.hpp"
#include "player/look.hpp"
#include "player/renderer.hpp"

namespace player {

/// How the head is framed: a perspective camera on +z looking at the neutral head's bounding box.
struct CameraSettings {
    float fov_y_deg = 18.f;  ///< vertical field of view
    float margin = 1.12f;    ///< >1 leaves room around the bounding box
    float pitch_deg = 0.f;   ///< camera above (+) or below (-) the face, orbiting the box centre
    float yaw_deg = 0.f;     ///< camera toward the face's left (+) or right (-)
    /// The framed box stops this far below the chin (feature point 2.1), as a fraction of the
    /// chin-to-crown height, so a long neck does not shrink the face; < 0 frames the whole mesh.
    float below_chin = 0.12f;
};

/// The Renderer backend that draws: one FaceMesh into an offscreen RGBA buffer; the only code
/// that touches GL/OSMesa.
/// Usage: OffscreenRenderer r(640, 480); r.set_mesh(head); per frame r.draw(pos, nrm);
/// r.read_bgr(mat). One context per object; not thread-safe; construction costs a few ms.
class OffscreenRenderer final : public Renderer {
public:
    /// Creates a GL 3.3 core OSMesa context of `width` x `height` (16..4096) pixels, with
    /// `msaa_samples` (0, 2 or 4) anti-aliasing, or with `smooth_edges` (msaa 0 only) a cheap
    /// pass over the aliased picture's changed part: a pixel on an edge of the geometry (high
    /// contrast and a depth jump) becomes the 3x3 Gaussian of its neighbourhood (OpenCV, CPU).
    /// Throws std::runtime_error when OSMesa cannot create the context or a shader fails to compile
    /// (the message carries the GL log). The first renderer of a process fixes glibc's mmap/trim
    /// thresholds (64/256 MiB) so that llvmpipe's per-frame buffers are reused instead of
    /// page-faulted in again every frame.
    OffscreenRenderer(int width, int height, int msaa_samples = 0, bool smooth_edges = false);
    ~OffscreenRenderer() override;

    /// Uploads the static topology (indices, parts, uvs) once and frames the camera on the
    /// mesh's bounding box (cut below the chin, see CameraSettings::below_chin). Must be called
    /// before draw(); calling it again replaces the mesh.
    void set_mesh(const FaceMesh& mesh) override;
    /// The still triangles are drawn once into a backdrop each frame is copied from, when they
    /// cover at least 1/16 of the picture; otherwise with the rest, every frame.
    void set_draw_indices(std::span<const std::uint32_t> moving,
                          std::span<const std::uint32_t> still) override;
    /// Binds a clone texture (copied to the GPU); spans must hold 2 and 1 values per vertex.
    void set_texture(const TextureBinding& texture) override;
    /// Removes the clone texture: every part goes back to its material colour.
    void clear_texture();
    void set_look(const Look& look) override;
    /// Back faces (clockwise seen from the camera) are skipped by default, which halves the work;
    /// turn it off for meshes whose triangles are not wound counter-clockwise seen from outside.
    void set_backface_culling(bool on);
    void set_camera(const CameraSettings& camera);

    /// Draws positions/normals (3 floats per vertex each, the set_mesh vertex count) and waits
    /// for the image. Normals need not be unit length.
    void draw(std::span<const float> positions, std::span<const float> normals) override;
    /// The last image: width*height*4 bytes RGBA, top row first (alpha is a depth code, 255
    /// on the background, for the edge smoothing). Valid until the next draw().
    [[nodiscard]] std::span<const std::uint8_t> read_rgba() const;
    /// The last image as top-down BGR (CV_8UC3), reusing `out`'s memory when it fits.
    void read_bgr(cv::Mat& out) const override;

    /// Pixel position (x right, y down, top-left origin) of a point in mesh coordinates under
    /// the current camera; for tests and overlays.
    [[nodiscard]] std::array<float, 2> project(const std::array<float, 3>& p) const;

    /// Triangles a frame shows: the mesh's, or the draw indices' (moving and still).
    [[nodiscard]] std::size_t drawn_triangle_count() const;
    /// Whether the last draw() started from the still triangles' backdrop.
    [[nodiscard]] bool draws_still_once() const;
    /// The mip level of the bound photo that is sampled (bilinear, one level): the one nearest
    /// a texel a pixel over the neutral head's photographed front in this framing; -1 unbound.
    [[nodiscard]] int photo_level() const;

    [[nodiscard]] int width() const override { return width_; }
    [[nodiscard]] int height() const override { return height_; }
    [[nodiscard]] double focal_length_px() const override;

private:
    struct Gl;
    void upload_materials();
    void stale_backdrop();
    void build_backdrop();
    void choose_photo_level();
    /// Draws the frame into rgba_; the box (GL's x0, y0, x1, y1) whose pixels it changed.
    std::array<int, 4> draw_frame(std::span<const float> positions, std::span<const float> normals);
    void smooth_edges(int x0, int y0, int x1, int y1);
    int width_;
    int height_;
    std::vector<std::uint8_t> rgba_;      // what GL draws into (OSMesa's buffer, read-backs)
    std::vector<std::uint8_t> smoothed_;  // with smooth_edges: rgba_ smoothed; else empty
    std::unique_ptr<Gl> gl_;
};

/// RendererFactory of OffscreenRenderers: what player_node runs with; `msaa_samples` 0 gets the
/// edge smoothing (a live player's default), 2 or 4 multisampling without it.
[[nodiscard]] std::unique_ptr<Renderer> make_offscreen_renderer(int width, int height,
                                                                int msaa_samples);

}  // namespace player
