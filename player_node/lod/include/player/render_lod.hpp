// SPDX-License-Identifier: MIT
// Render level of detail: the triangles a renderer draws for a FaceMesh. The deformer keeps the
// full mesh (its normals, its regions); the renderer draws fewer, larger triangles where nothing
// moves and nothing is painted, because llvmpipe's cost follows the 4x4 pixel blocks a triangle
// touches more than the pixels it covers.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "player/deformer.hpp"
#include "player/face_mesh.hpp"
#include "player/look.hpp"

namespace player {

/// A per-vertex quantity the picture also depends on (a clone photo's UVs and weights): a removed
/// vertex must find it interpolated by the coarse triangle within `tolerance`.
struct LodField {
    std::span<const float> values;  ///< `dims` per vertex
    std::size_t dims = 1;
    double tolerance = 0;
};

struct RenderLodOptions {
    /// Largest distance of the simplified surface from the full one in the neutral pose, metres
    /// (meshoptimizer's error bound). 0.4 mm is under a pixel for a head filling 640x480.
    float max_error_m = 0.0004f;
    /// A removed vertex whose motion under a FAP at its probe value (1000, far beyond speech) or
    /// under a morph target strays by more than this from the coarse triangle standing for it is
    /// kept, metres.
    float bend_m = 0.00025f;
    /// Checked besides the motions, the morph targets and the mesh's detail fields.
    std::vector<LodField> fields;
};

/// The fields that keep a clone's photo where the full mesh has it: its UVs within half a texel,
/// its weight within 0.25 (where it fades out, to the part's tone, which is taken from the photo).
[[nodiscard]] std::vector<LodField> photo_lod_fields(const TextureBinding& photo);

/// What render_lod_indices() did, for logs and tests.
struct RenderLodStats {
    std::size_t triangles_before = 0;
    std::size_t triangles_after = 0;
    std::size_t removed_vertices = 0;  ///< vertices no drawn triangle uses any more
};

/// Index buffer for drawing `neutral` as `deformer` animates it. The skin, the hair
/// cap and the clothes are simplified in the neutral pose (each part on its own, its border
/// locked, so parts keep their seams; feature points stay). Then every vertex that went is
/// compared with the coarse triangle nearest it, through what that triangle interpolates: the
/// motion of each FAP at a probe value (both signs; the head's rotation is rigid and skipped),
/// each morph target, the painted hair and brow fields (to 0.03), and `options.fields` (a
/// clone's photo: photo_lod_fields). Vertices that stray are kept and the parts simplified again,
/// until none strays. The result is ordered for the vertex cache. Vertex data are untouched: the
/// same positions and normals feed both meshes every frame. Deterministic.
[[nodiscard]] std::vector<std::uint32_t> render_lod_indices(const FaceMesh& neutral,
                                                            const Deformer& deformer,
                                                            const RenderLodOptions& options = {},
                                                            RenderLodStats* stats = nullptr);

/// Triangles to draw every frame, and those nothing ever moves.
struct DrawLists {
    std::vector<std::uint32_t> moving;
    std::vector<std::uint32_t>
            still;  ///< no FAP (head rotation included) nor morph target moves them
};

/// Splits `triangles` (3 indices each, e.g. render_lod_indices' or the mesh's own) into those a
/// FAP or morph target can move and those it cannot (the shoulders): a renderer draws the still
/// ones once and starts each frame from that picture (Renderer::set_draw_indices).
[[nodiscard]] DrawLists split_still(const FaceMesh& neutral, const Deformer& deformer,
                                    std::span<const std::uint32_t> triangles);

/// What player_node draws: the render LOD (keeping `photo`'s UVs and weights when a clone's photo
/// is given), or the mesh's own triangles when not `simplified`, split by split_still.
[[nodiscard]] DrawLists make_draw_lists(const FaceMesh& neutral, const Deformer& deformer,
                                        const std::optional<TextureBinding>& photo,
                                        bool simplified);

}  // namespace player
