// SPDX-License-Identifier: MIT
// Head rotation weights down the neck, and the head rotation.
#include "deform_head.hpp"

#include "fap/fap_table.hpp"

namespace player::deform {

Head::Head(const NeutralFace& face) {
    const fap::Fapu& fapu = face.fapu;
    Vec3 pivot;
    if (face.feature_vertex("7.1") >= 0) {
        pivot = face.feature_position("7.1");
    } else {
        const Vec3 eye = 0.5 * (face.feature_position("3.5") + face.feature_position("3.6"));
        pivot = Vec3(0, eye.y() - 1.5 * fapu.ens0, eye.z() - 1.6 * fapu.es0);
    }
    pivot_ = arr(pivot);
    for (std::size_t v = 0; v < face.vertex_count; ++v) {
        const Part p = face.parts[v];
        double w = 1;
        if (p == Part::Clothes) {
            continue;  // the shoulders stay where they are
        }
        if (p == Part::Skin || p == Part::Hair) {
            w = smoothstep(pivot.y() - 1.4 * fapu.ens0, pivot.y() - 0.1 * fapu.ens0,
                           face.position(v).y());
        }
        if (w >= 1.0) {
            full_.push_back(static_cast<std::uint32_t>(v));
        } else if (w > 1e-4) {
            partial_.push_back({static_cast<std::uint32_t>(v), static_cast<float>(w)});
        }
    }
}

void Head::apply(const FapInput& in, std::span<float> out) const {
    if (!in.active(48) && !in.active(49) && !in.active(50)) {
        return;
    }
    // yaw * pitch * roll
    const auto& ap = fap::fap_info(48).direction;
    const auto& ay = fap::fap_info(49).direction;
    const auto& ar = fap::fap_info(50).direction;
    const Eigen::Quaterniond q = Eigen::AngleAxisd(in.value(49) * 1e-5, Vec3(ay.x, ay.y, ay.z)) *
                                 Eigen::AngleAxisd(in.value(48) * 1e-5, Vec3(ap.x, ap.y, ap.z)) *
                                 Eigen::AngleAxisd(in.value(50) * 1e-5, Vec3(ar.x, ar.y, ar.z));
    const Vec3 pivot = vec(pivot_);
    const Eigen::Matrix3d full = q.toRotationMatrix();
    for (const auto v : full_) {
        rotate_about(out, v, full, pivot);
    }
    const Eigen::Quaterniond id = Eigen::Quaterniond::Identity();
    for (const auto& [v, w] : partial_) {
        rotate_about(out, v, id.slerp(w, q).toRotationMatrix(), pivot);
    }
}

}  // namespace player::deform
