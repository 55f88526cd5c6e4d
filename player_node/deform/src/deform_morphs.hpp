// SPDX-License-Identifier: MIT
// Morph targets: per-vertex deltas, driven by a FAP ("fap:open_jaw@512") or by a set weight.
#pragma once

#include <span>
#include <vector>

#include "neutral_face.hpp"

namespace player::deform {

class Morphs {
public:
    /// FAP_REQUIRE-fails on a target whose deltas are not 3 floats per vertex.
    explicit Morphs(const FaceMesh& mesh);

    [[nodiscard]] std::size_t size() const { return deltas_.size(); }
    /// FAP that drives target `t`, 0 if none; throws std::out_of_range for a bad index.
    [[nodiscard]] int fap(std::size_t t) const { return fap_.at(t); }

    /// Adds every target at its weight (FAP value / the value the full target stands for, or
    /// `weights[t]` for a target no FAP drives) and marks the driving FAPs in `in.by_morph`, so
    /// they move nothing else.
    void apply(std::span<const float> weights, FapInput& in, std::span<float> out) const;

private:
    std::vector<std::vector<float>> deltas_;
    std::vector<int> fap_;
    std::vector<double> unit_value_;  ///< FAP value the full target stands for
};

}  // namespace player::deform
