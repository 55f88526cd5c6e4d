// SPDX-License-Identifier: MIT
// The eyelids: FAPs 19..22 rotate each lid about its eyeball's x axis.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "deform_eyes.hpp"
#include "neutral_face.hpp"

namespace player::deform {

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
    double clear_radius = 0;  ///< a closing lid slides over the eyeball at least this far out
    std::vector<LidVertex> vertices;
};

/// Upper and lower, left and right lids. A lid is its part's vertices (or, on a mesh without lid
/// parts, the skin near its feature point); each turns by the angle that closes the margin onto
/// the facing lid at that x, fading away from the margin.
class Lids {
public:
    Lids(const NeutralFace& face, const Eyes& eyes);

    /// Turns every active lid so that its feature point reaches its height exactly; a closing
    /// lid's vertices are lifted off the eyeball (to its clear radius) as it closes, or a mesh
    /// whose lid skin starts inside the eyeball's sphere would show the iris through it.
    void apply(const FapInput& in, std::span<float> out) const;

private:
    std::array<Lid, 4> lids_;
};

}  // namespace player::deform
