// SPDX-License-Identifier: MIT
// FaceMesh: the plain-data face model shared by the model generator, glTF I/O, deformer and
// renderer.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fap/fapu.hpp"
#include "fap/feature_points.hpp"

namespace player {

/// What a vertex belongs to: decides its material in the renderer and which FAPs move it rigidly.
enum class Part : std::uint8_t {
    Skin,
    Lips,
    MouthInside,
    UpperTeeth,
    LowerTeeth,
    Tongue,
    LeftEyeWhite,  ///< subject's left eyeball (sclera)
    RightEyeWhite,
    LeftIris,  ///< iris and pupil are part of the eyeball for rotation
    RightIris,
    LeftPupil,
    RightPupil,
    UpperLeftLid,
    LowerLeftLid,
    UpperRightLid,
    LowerRightLid,
    Brow,
    Hair,
    Clothes,     ///< shoulders and chest: never moved by a FAP
    EyeSockets,  ///< the back of the eye sockets, seen only through the slits: moved by the head
};
inline constexpr int kNumParts = 20;

/// A named blend shape: per-vertex position deltas (same vertex count as the mesh).
struct MorphTarget {
    std::string name;
    std::vector<float> deltas;  ///< xyz interleaved
};

/// A triangle mesh in MPEG-4 face axes (+x = the face's own left, +y up, +z toward the viewer),
/// metres. positions/normals/uvs are interleaved per vertex; indices are triangles.
struct FaceMesh {
    std::vector<float> positions;        ///< 3 per vertex
    std::vector<float> normals;          ///< 3 per vertex (recomputed after deformation)
    std::vector<float> uvs;              ///< 2 per vertex, or empty (clone texture coordinates)
    std::vector<std::uint32_t> indices;  ///< 3 per triangle
    std::vector<Part> parts;             ///< 1 per vertex
    /// 2 per vertex, or empty: hair coverage and brow density fields for the renderer, 0.5 on
    /// the part's border, linear in the distance to it (so the border is smooth whatever the
    /// triangles); with them Hair/Brow vertices take the skin colour and the fields paint.
    std::vector<float> detail;
    /// Vertex index of each of the 84 feature points (fap::feature_point_index order), -1 if none.
    std::array<std::int32_t, fap::kNumFeaturePoints> feature_vertex{};
    std::vector<MorphTarget> morph_targets;

    [[nodiscard]] std::size_t vertex_count() const { return positions.size() / 3; }
    [[nodiscard]] std::size_t triangle_count() const { return indices.size() / 3; }
    /// The neutral positions of the mapped feature points (for FAPU and clone texturing).
    [[nodiscard]] fap::FeaturePointSet feature_points() const;
    /// Vertex index of feature point `id`, or -1 when it is not mapped.
    [[nodiscard]] std::int32_t vertex_of(fap::FeaturePointId id) const;
};

/// Whether `p` belongs to the subject's left (or right) eyeball: sclera, iris or pupil, the
/// parts that turn as one sphere.
[[nodiscard]] constexpr bool is_eyeball(Part p, bool left) {
    return left ? (p == Part::LeftEyeWhite || p == Part::LeftIris || p == Part::LeftPupil)
                : (p == Part::RightEyeWhite || p == Part::RightIris || p == Part::RightPupil);
}

struct Sphere {
    fap::Vec3 centre;
    double radius = 0;
};
/// The sphere through the left (or right) eyeball's vertices, by least squares: what the eye
/// turns about. nullopt when it has fewer than 10 vertices or they fit no sphere.
[[nodiscard]] std::optional<Sphere> eyeball_sphere(const FaceMesh& mesh, bool left);

/// Name of a part ("Skin", "LeftIris", ...), as used in glTF extras and messages.
[[nodiscard]] std::string_view part_name(Part part);
/// Part for a name written by part_name(); nullopt when the name is unknown.
[[nodiscard]] std::optional<Part> parse_part(std::string_view name);

/// Area-weighted vertex normals of a triangle mesh: `normals` (3 per vertex, same size as
/// `positions`) is overwritten. Allocation-free; vertices in no triangle get (0, 0, 1).
void compute_normals(std::span<const float> positions, std::span<const std::uint32_t> indices,
                     std::span<float> normals);

}  // namespace player
