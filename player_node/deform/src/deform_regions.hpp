// SPDX-License-Identifier: MIT
// Translational FAPs: each moves its feature point's skin region along its MPEG-4 direction.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "neutral_face.hpp"

namespace player::deform {

class Jaw;

/// One region of (vertex, weight) pairs per translational FAP. The FAP-table regions (lips,
/// brows, cheeks, tongue, nose, ears) are geodesic raised cosines around their feature points,
/// blended per axis by inverse distance so each point moves by exactly its own FAP and the skin
/// between points interpolates; jaw thrust/shift and eyeball thrust get theirs from set().
class TranslationRegions {
public:
    explicit TranslationRegions(const NeutralFace& face);

    /// Gives `fap` a region another mechanism built (the jaw's or an eyeball's vertices).
    void set(int fap, std::vector<Influence> region);
    [[nodiscard]] std::size_t size(int fap) const;

    /// Moves every active FAP's region by value x FAPU. A lowering lower-lip value already holds
    /// the drop the jaw (at `jaw_angle`) gives its point, so `jaw` takes that part out.
    void apply(const FapInput& in, const Jaw& jaw, double jaw_angle, std::span<float> out) const;

private:
    std::array<std::vector<Influence>, fap::kNumFaps + 1> regions_;
    std::array<std::array<float, 3>, fap::kNumFaps + 1> direction_{};
};

}  // namespace player::deform
