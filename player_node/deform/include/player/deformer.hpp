// SPDX-License-Identifier: MIT
// Deformer: MPEG-4 FAP frames -> deformed vertex positions and normals of one FaceMesh.
#pragma once

#include <array>
#include <memory>
#include <span>
#include <vector>

#include "fap/fap_frame.hpp"
#include "fap/fapu.hpp"
#include "player/face_mesh.hpp"

namespace player {

/// Low-level FAP values (index = FAP number, 0..2 unused) as doubles in FAP units.
using FapValues = std::array<double, fap::kNumFaps + 1>;

/// Deforms one neutral face by FAP frames, in the Face Animation Table spirit: every low-level
/// FAP moves its feature point along its MPEG-4 direction by value x FAPU and the skin around it
/// follows with raised-cosine weights over geodesic (edge-path) distance, restricted to sensible
/// parts. Jaw, eyelids, eyeballs and head are rotations; visemes and expressions expand through
/// expression_tables.hpp. FAPU come from the mesh's own neutral feature points, so one stream
/// animates any face.
///
///     player::Deformer deformer(mesh);            // precomputes all weights (milliseconds)
///     deformer.apply(frame, positions, normals);  // per frame, allocation-free
class Deformer {
public:
    /// Precomputes the influence regions. Throws fap::InputError when the mesh lacks the FAPU
    /// feature points (3.1, 3.3, 3.5, 3.6, 9.15, 2.2, 8.3, 8.4) or they are degenerate, and
    /// FAP_REQUIRE-fails on an inconsistent mesh (sizes, indices out of range).
    explicit Deformer(const FaceMesh& neutral);

    /// Writes the deformed positions and recomputed normals (3 floats per vertex each, sizes
    /// must equal the mesh's positions). Unmasked FAPs count as 0, so an empty frame gives the
    /// neutral mesh. Allocation-free; never throws for any frame content.
    void apply(const fap::FapFrame& frame, std::span<float> out_positions,
               std::span<float> out_normals) const;
    /// Same, from already resolved low-level values (see resolve_faps); `out_normals` may be
    /// empty to skip the normal recomputation.
    void apply_values(const FapValues& values, std::span<float> out_positions,
                      std::span<float> out_normals) const;

    /// Low-level values of a frame: FAP 1/2 expanded through the viseme/expression tables, an
    /// explicitly masked low-level FAP overriding the table's value for that FAP.
    [[nodiscard]] static FapValues resolve_faps(const fap::FapFrame& frame);

    /// Deformed positions of all mapped feature points for `frame` (unmapped points absent).
    /// Allocates; meant for tests and tools.
    [[nodiscard]] fap::FeaturePointSet deformed_feature_points(const fap::FapFrame& frame) const;

    /// Weight (usually 0..1) of a morph target that no FAP drives; the player sets them.
    /// Throws std::out_of_range for a bad index.
    void set_morph_weight(std::size_t target, float weight);
    /// FAP number that drives morph target `target` ("fap:open_jaw", "fap:3"), 0 if none.
    [[nodiscard]] int morph_fap(std::size_t target) const;

    [[nodiscard]] const fap::Fapu& fapu() const;
    [[nodiscard]] std::size_t vertex_count() const;
    /// Number of (vertex, weight) pairs FAP `fap` moves by translation (for tests/docs).
    [[nodiscard]] std::size_t region_size(int fap) const;

private:
    /// One unit per mechanism (regions, jaw, lids, eyes, head, tongue, morphs; src/deform_*),
    /// built once and shared by copies: only the morph weights belong to one Deformer.
    struct Mechanisms;
    std::shared_ptr<const Mechanisms> mechanisms_;
    std::vector<float> morph_weight_;  ///< per morph target, used where no FAP drives it
};

}  // namespace player
