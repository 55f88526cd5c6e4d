// SPDX-License-Identifier: MIT
// The eyeballs: gaze (FAPs 23..26) turns them about their fitted centres; pupils dilate (29, 30).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "neutral_face.hpp"

namespace player::deform {

/// One eyeball: its centre (a sphere fitted to its vertices) and the pupil/iris vertices'
/// polar angles from the gaze axis, which dilation remaps.
struct Eye {
    std::array<double, 3> centre{};
    std::vector<std::uint32_t> vertices;  ///< sclera, iris, pupil
    std::vector<std::uint32_t> pupil;     ///< pupil and iris vertices, for dilation
    std::vector<float> pupil_angle;       ///< neutral polar angle from the gaze axis
    double pupil_edge = 0;                ///< neutral pupil and iris polar radii (rad)
    double iris_edge = 0;
};

/// Both eyes, left (index 0) and right; thrust (27, 28) moves an eye's centre forward.
class Eyes {
public:
    explicit Eyes(const NeutralFace& face);

    [[nodiscard]] const Eye& eye(std::size_t e) const { return eyes_.at(e); }
    /// Every vertex of eye `e` with weight 1: the region of its thrust FAP.
    [[nodiscard]] std::vector<Influence> thrust_region(std::size_t e) const;

    /// Dilates the pupils, then turns each eyeball about its (possibly thrust) centre.
    void apply(const FapInput& in, std::span<float> out) const;

private:
    std::array<Eye, 2> eyes_;
};

}  // namespace player::deform
