// SPDX-License-Identifier: MIT
// Tongue roll (FAP 47): both sides of the tongue turn up about its midline.
#pragma once

#include <span>
#include <vector>

#include "neutral_face.hpp"

namespace player::deform {

class TongueRoll {
public:
    /// The tongue's vertices and their signed lateral offsets from its midline (6.1); none when
    /// the mesh does not map 6.1.
    explicit TongueRoll(const NeutralFace& face);
    void apply(const FapInput& in, std::span<float> out) const;

private:
    std::vector<Influence> offsets_;  ///< weight = lateral offset (metres)
};

}  // namespace player::deform
