// SPDX-License-Identifier: MIT
// The jaw: open_jaw (FAP 3) rotates it about the temporomandibular axis.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "neutral_face.hpp"

namespace player::deform {

/// Rotation about an x-parallel axis through the temporomandibular joints (10.7..10.10, else
/// below and behind the eyes). Lower teeth and tongue turn fully; skin, lips and mouth inside
/// by a weight that splits at the lips and fades toward the neck and the joint.
class Jaw {
public:
    explicit Jaw(const NeutralFace& face);

    /// The jaw's vertices and weights: also the region of jaw thrust and shift (FAPs 14, 15).
    [[nodiscard]] const std::vector<Influence>& influences() const { return influences_; }

    /// Angle (rad) that lowers 2.1 by open_jaw x MNS; 0 when FAP 3 is inactive or 2.1 unmapped.
    [[nodiscard]] double angle(const FapInput& in) const;
    /// A lower-lip FAP's displacement (`amount`, metres) less the part of its point's drop the
    /// jaw at `angle` already gives (lowering values only, at most the value).
    [[nodiscard]] double without_own_drop(int fap, double amount, double angle,
                                          const std::vector<float>& neutral) const;
    void rotate(double angle, std::span<float> out) const;

private:
    std::array<double, 3> axis_{};
    int chin_vertex_ = -1;
    std::vector<Influence> influences_;
    /// Jaw weight at the feature point of each lower-lip FAP (5, 10, 11, 52, 57, 58), else 0,
    /// and that point's vertex.
    std::array<float, fap::kNumFaps + 1> lip_weight_{};
    std::array<int, fap::kNumFaps + 1> lip_vertex_{};
};

}  // namespace player::deform
