// SPDX-License-Identifier: MIT
// Tongue roll: lateral offsets from the tongue's midline, turned up by FAP 47.
#include "deform_tongue.hpp"

namespace player::deform {

TongueRoll::TongueRoll(const NeutralFace& face) {
    if (face.feature_vertex("6.1") < 0) {
        return;
    }
    const double x0 = face.feature_position("6.1").x();
    for (std::size_t v = 0; v < face.vertex_count; ++v) {
        if (face.parts[v] == Part::Tongue) {
            offsets_.push_back(
                    {static_cast<std::uint32_t>(v), static_cast<float>(face.position(v).x() - x0)});
        }
    }
}

void TongueRoll::apply(const FapInput& in, std::span<float> out) const {
    if (!in.active(47) || offsets_.empty()) {
        return;
    }
    const double angle = std::clamp(in.value(47) * 1e-5, -0.5, 1.2);
    const double ca = std::cos(angle), sa = std::sin(angle);
    for (const auto& [v, dx] : offsets_) {
        out[v * 3u] += static_cast<float>(dx * (ca - 1.0));
        out[v * 3u + 1] += static_cast<float>(std::abs(dx) * sa);
    }
}

}  // namespace player::deform
