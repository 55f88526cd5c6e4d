// SPDX-License-Identifier: MIT
// Deformer: MPEG-4 FAP frames -> deformed vertex positions and normals of one FaceMesh.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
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
    [[nodiscard]] int morph_fap(std::size_t target) const { return morph_fap_.at(target); }

    [[nodiscard]] const fap::Fapu& fapu() const { return fapu_; }
    [[nodiscard]] std::size_t vertex_count() const { return neutral_.size() / 3; }
    /// Number of (vertex, weight) pairs FAP `fap` moves by translation (for tests/docs).
    [[nodiscard]] std::size_t region_size(int fap) const;

    struct Influence {
        std::uint32_t vertex;
        float weight;
    };
    struct LidVertex {
        std::uint32_t vertex;
        float full_angle;  ///< rotation (rad) about the eye's x axis that closes the lid here
    };
    struct Lid {
        int fap = 0;               ///< 19..22
        int feature_vertex = -1;   ///< 3.1 .. 3.4
        int opposite_vertex = -1;  ///< the facing lid's feature vertex (3.3 for 3.1)
        double sign = 1.0;         ///< +1 upper lid (closes downward), -1 lower lid
        std::array<double, 3> centre{};
        std::vector<LidVertex> vertices;
    };
    struct Eye {
        std::array<double, 3> centre{};
        std::vector<std::uint32_t> vertices;  ///< sclera, iris, pupil
        std::vector<std::uint32_t> pupil;     ///< pupil and iris vertices, for dilation
        std::vector<float> pupil_angle;       ///< neutral polar angle from the gaze axis
        double pupil_edge = 0;                ///< neutral pupil and iris polar radii (rad)
        double iris_edge = 0;
    };

private:
    void apply_translation(int fap, double amount, std::span<float> out) const;

    std::vector<float> neutral_;
    std::vector<std::uint32_t> indices_;
    fap::Fapu fapu_;
    std::array<std::vector<Influence>, fap::kNumFaps + 1> regions_;
    std::array<std::array<float, 3>, fap::kNumFaps + 1> direction_{};
    std::array<std::int32_t, fap::kNumFeaturePoints> feature_vertex_{};
    // Jaw: rotation about an x-parallel axis through jaw_axis_ (the temporomandibular joints).
    std::array<double, 3> jaw_axis_{};
    int chin_vertex_ = -1;
    std::vector<Influence> jaw_;
    /// Jaw weight at the feature point of each lower-lip FAP (5, 10, 11, 52, 57, 58), else 0.
    std::array<float, fap::kNumFaps + 1> lip_jaw_weight_{};
    std::array<Lid, 4> lids_;
    std::array<Eye, 2> eyes_;
    // Head: rotation about 7.1, blended down the neck.
    std::array<double, 3> head_pivot_{};
    std::vector<Influence> head_partial_;   ///< 0 < weight < 1
    std::vector<std::uint32_t> head_full_;  ///< weight 1
    // Tongue roll: tongue vertices and their signed lateral offset from the tongue's midline.
    std::vector<Influence> tongue_roll_;
    // Morph targets.
    std::vector<std::vector<float>> morph_deltas_;
    std::vector<int> morph_fap_;
    std::vector<double> morph_unit_value_;  ///< FAP value the full target stands for
    std::vector<float> morph_weight_;
};

}  // namespace player
