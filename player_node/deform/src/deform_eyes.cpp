// SPDX-License-Identifier: MIT
// Eyeball sphere fits, pupil dilation and gaze rotation.
#include "deform_eyes.hpp"

#include <Eigen/Dense>

#include "fap/fap_table.hpp"

namespace player::deform {
Eyes::Eyes(const NeutralFace& face) {
    const fap::Fapu& fapu = face.fapu;
    const auto& parts = face.parts;
    const std::size_t nv = face.vertex_count;
    for (int e = 0; e < 2; ++e) {
        const bool left = e == 0;
        Eye& eye = eyes_[static_cast<std::size_t>(e)];
        for (std::size_t v = 0; v < nv; ++v) {
            if (is_eyeball(parts[v], left)) {
                eye.vertices.push_back(static_cast<std::uint32_t>(v));
            }
        }
        const Vec3 pupil = face.feature_position(left ? "3.5" : "3.6");
        const auto sphere = eyeball_sphere(face.mesh, left);
        const Vec3 centre = sphere ? Vec3(sphere->centre.x, sphere->centre.y, sphere->centre.z)
                                   : pupil - Vec3(0, 0, 1.15 * fapu.irisd0);
        eye.centre = arr(centre);
        const double radius = (pupil - centre).norm();
        eye.pupil_edge =
                std::asin(std::clamp(fapu.irisd0 / 6.0 / std::max(radius, 1e-9), 0.0, 1.0));
        eye.iris_edge = std::asin(std::clamp(fapu.irisd0 / 2.0 / std::max(radius, 1e-9), 0.0, 1.0));
        for (const auto v : eye.vertices) {
            const Part p = parts[v];
            if (p == Part::LeftPupil || p == Part::RightPupil || p == Part::LeftIris ||
                p == Part::RightIris) {
                const Vec3 d = (face.position(v) - centre).normalized();
                eye.pupil.push_back(v);
                eye.pupil_angle.push_back(
                        static_cast<float>(std::acos(std::clamp(d.z(), -1.0, 1.0))));
            }
        }
        // Measured edges beat the nominal ones when the mesh has real pupil/iris parts.
        double max_pupil = 0, max_iris = 0;
        for (std::size_t i = 0; i < eye.pupil.size(); ++i) {
            const Part p = parts[eye.pupil[i]];
            ((p == Part::LeftPupil || p == Part::RightPupil) ? max_pupil : max_iris) =
                    std::max((p == Part::LeftPupil || p == Part::RightPupil) ? max_pupil : max_iris,
                             double(eye.pupil_angle[i]));
        }
        if (max_pupil > 0 && max_iris > max_pupil) {
            eye.pupil_edge = max_pupil;
            eye.iris_edge = max_iris;
        }
    }
}

std::vector<Influence> Eyes::thrust_region(std::size_t e) const {
    std::vector<Influence> region;
    for (const auto v : eyes_.at(e).vertices) {
        region.push_back({v, 1.0f});
    }
    return region;
}

void Eyes::apply(const FapInput& in, std::span<float> out) const {
    // Pupils, then eyeball rotation about the (possibly thrust) centre.
    for (std::size_t e = 0; e < 2; ++e) {
        const Eye& eye = eyes_[e];
        if (eye.vertices.empty()) {
            continue;
        }
        Vec3 c = vec(eye.centre);
        const int thrust = e == 0 ? 27 : 28;
        if (in.active(thrust)) {
            c.z() += in.value(thrust) * in.fapu.es0 / 1024.0;
        }
        const int dil = e == 0 ? 29 : 30;
        if (in.active(dil) && !eye.pupil.empty()) {
            const double radius = std::sin(eye.pupil_edge);
            const double rp = std::clamp(
                    radius + 0.5 * in.value(dil) * in.fapu.irisd0 / 1024.0 /
                                     std::max(1e-9, (vertex(in.neutral, eye.pupil.front()) -
                                                     vec(eye.centre))
                                                            .norm()),
                    0.15 * radius, 0.9 * std::sin(eye.iris_edge));
            const double ap = std::asin(rp), a0 = eye.pupil_edge, ai = eye.iris_edge;
            for (std::size_t i = 0; i < eye.pupil.size(); ++i) {
                const double a = eye.pupil_angle[i];
                const double na =
                        a <= a0 ? a * ap / a0 : ap + (a - a0) * (ai - ap) / std::max(ai - a0, 1e-9);
                const std::size_t k = eye.pupil[i] * 3u;
                const Vec3 d = Vec3(out[k], out[k + 1], out[k + 2]) - c;
                const double r = d.norm();
                const double s = std::sin(a);
                if (s < 1e-9) {
                    continue;
                }
                const double qx = d.x() / (r * s), qy = d.y() / (r * s);
                const Vec3 nd = c + r * Vec3(qx * std::sin(na), qy * std::sin(na), std::cos(na));
                out[k] = static_cast<float>(nd.x());
                out[k + 1] = static_cast<float>(nd.y());
                out[k + 2] = static_cast<float>(nd.z());
            }
        }
        const int yaw = e == 0 ? 23 : 24, pitch = e == 0 ? 25 : 26;
        if (in.active(yaw) || in.active(pitch)) {
            const auto& dy = fap::fap_info(yaw).direction;
            const auto& dp = fap::fap_info(pitch).direction;
            const Eigen::Matrix3d r =
                    (Eigen::AngleAxisd(in.value(yaw) * 1e-5, Vec3(dy.x, dy.y, dy.z)) *
                     Eigen::AngleAxisd(in.value(pitch) * 1e-5, Vec3(dp.x, dp.y, dp.z)))
                            .toRotationMatrix();
            for (const auto v : eye.vertices) {
                rotate_about(out, v, r, c);
            }
        }
    }
}

}  // namespace player::deform
