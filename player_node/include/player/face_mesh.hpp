// SPDX-License-Identifier: MIT
// FaceMesh: the plain-data face model shared by the model generator, glTF I/O, deformer and renderer.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "fap/feature_points.hpp"
#include "fap/fapu.hpp"

namespace player {

/// What a vertex belongs to: decides its material in the renderer and which FAPs move it rigidly.
enum class Part : std::uint8_t {
    Skin,
    Lips,
    MouthInside,
    UpperTeeth,
    LowerTeeth,
    Tongue,
    LeftEyeWhite,   ///< subject's left eyeball (sclera)
    RightEyeWhite,
    LeftIris,       ///< iris and pupil are part of the eyeball for rotation
    RightIris,
    LeftPupil,
    RightPupil,
    UpperLeftLid,
    LowerLeftLid,
    UpperRightLid,
    LowerRightLid,
    Brow,
    Hair,
};
inline constexpr int kNumParts = 18;

/// A named blend shape: per-vertex position deltas (same vertex count as the mesh).
struct MorphTarget {
    std::string name;
    std::vector<float> deltas;  ///< xyz interleaved
};

/// A triangle mesh in MPEG-4 face axes (+x = the face's own left, +y up, +z toward the viewer),
/// metres. positions/normals/uvs are interleaved per vertex; indices are triangles.
struct FaceMesh {
    std::vector<float> positions;       ///< 3 per vertex
    std::vector<float> normals;         ///< 3 per vertex (recomputed after deformation)
    std::vector<float> uvs;             ///< 2 per vertex, or empty (clone texture coordinates)
    std::vector<std::uint32_t> indices; ///< 3 per triangle
    std::vector<Part> parts;            ///< 1 per vertex
    /// Vertex index of each of the 84 feature points (fap::feature_point_index order), -1 if none.
    std::array<std::int32_t, fap::kNumFeaturePoints> feature_vertex{};
    std::vector<MorphTarget> morph_targets;

    [[nodiscard]] std::size_t vertex_count() const { return positions.size() / 3; }
    [[nodiscard]] std::size_t triangle_count() const { return indices.size() / 3; }
    /// The neutral positions of the mapped feature points (for FAPU and clone texturing).
    [[nodiscard]] fap::FeaturePointSet feature_points() const;
};

}  // namespace player
