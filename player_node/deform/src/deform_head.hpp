// SPDX-License-Identifier: MIT
// The head: FAPs 48..50 (pitch, yaw, roll) turn it about 7.1, blended down the neck.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "neutral_face.hpp"

namespace player::deform {

/// Rotation about 7.1 (else a point below and behind the eyes). Everything above the neck
/// turns fully; neck skin and hair follow by a weight that fades downward (slerp from identity).
class Head {
public:
    explicit Head(const NeutralFace& face);
    void apply(const FapInput& in, std::span<float> out) const;

private:
    std::array<double, 3> pivot_{};
    std::vector<Influence> partial_;   ///< 0 < weight < 1
    std::vector<std::uint32_t> full_;  ///< weight 1
};

}  // namespace player::deform
