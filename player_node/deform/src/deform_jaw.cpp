// SPDX-License-Identifier: MIT
// Jaw weights (side-view jaw line, lip split by geodesic distance) and the jaw rotation.
#include "deform_jaw.hpp"

#include "fap/fap_table.hpp"

namespace player::deform {
namespace {

/// A point of the jaw's axis, on the midline (x = 0): the mean of the temporomandibular points
/// (10.7..10.10) nudged down and back, else a point below and behind the eyes.
Vec3 joint_axis_point(const NeutralFace& face) {
    const fap::Fapu& fapu = face.fapu;
    const double s = fapu.es0 / 0.063;
    Vec3 j = Vec3::Zero();
    int nj = 0;
    for (const char* id : {"10.7", "10.8", "10.9", "10.10"}) {
        if (face.feature_vertex(id) >= 0) {
            j += face.feature_position(id);
            ++nj;
        }
    }
    if (nj > 0) {
        j = j / nj + Vec3(0, -0.004 * s, 0.010 * s);
    } else {
        const Vec3 eye = 0.5 * (face.feature_position("3.5") + face.feature_position("3.6"));
        j = Vec3(0, eye.y() - 0.6 * fapu.ens0, eye.z() - 1.3 * fapu.es0);
    }
    j.x() = 0;
    return j;
}

// Around each lip corner the jaw's weight is 0 within this share of the mouth width and full
// beyond the second: a tracker's corner FAPs carry the corner's real drop with the jaw, and a
// corner also dragged by the jaw fell twice as far (the avatar's mouth narrowed as it opened).
constexpr double kCornerHeld = 0.04;
constexpr double kCornerFade = 0.5;

}  // namespace

Jaw::Jaw(const NeutralFace& face) {
    const fap::Fapu& fapu = face.fapu;
    const auto& parts = face.parts;
    const std::size_t nv = face.vertex_count;
    chin_vertex_ = face.feature_vertex("2.1");
    const Vec3 j = joint_axis_point(face);
    axis_ = arr(j);
    const Vec3 corners = 0.5 * (face.feature_position("8.3") + face.feature_position("8.4"));
    // Outer and, where mapped, inner corners.
    const FadeNear corner_hold(face, {"8.3", "8.4", "2.4", "2.5"}, kCornerHeld * fapu.mw0,
                               kCornerFade * fapu.mw0);
    const Vec3 mouth = 0.5 * (face.feature_position("2.2") +
                              (face.feature_vertex("2.3") >= 0 ? face.feature_position("2.3")
                                                               : face.feature_position("2.2")));
    const double y_chin =
            chin_vertex_ >= 0 ? face.feature_position("2.1").y() : mouth.y() - 2.2 * fapu.mns0;
    std::vector<std::uint32_t> up_seeds, lo_seeds;
    for (const char* id : {"2.2", "2.6", "2.7", "8.1", "8.5", "8.6", "9.15"}) {
        if (face.feature_vertex(id) >= 0)
            up_seeds.push_back(static_cast<std::uint32_t>(face.feature_vertex(id)));
    }
    for (const char* id : {"2.3", "2.8", "2.9", "8.2", "8.7", "8.8", "2.10", "2.1"}) {
        if (face.feature_vertex(id) >= 0)
            lo_seeds.push_back(static_cast<std::uint32_t>(face.feature_vertex(id)));
    }
    const double reach = 3.0 * fapu.mw0;
    const auto du = geodesic(face.graph, parts, up_seeds, reach, kLipArea);
    const auto dl = lo_seeds.empty() ? std::vector<float>(nv, kInf)
                                     : geodesic(face.graph, parts, lo_seeds, reach, kLipArea);
    // The jaw line in the side view: from the lip corners back up to the joint.
    const Eigen::Vector2d a(corners.z(), corners.y()), b(j.z(), j.y());
    const Eigen::Vector2d dir = (b - a).normalized();
    const double below_sign = [&] {
        const Eigen::Vector2d q(chin_vertex_ >= 0 ? face.feature_position("2.1").z() : corners.z(),
                                y_chin);
        const double cr = dir.x() * (q - a).y() - dir.y() * (q - a).x();
        return cr < 0 ? -1.0 : 1.0;
    }();
    for (std::size_t v = 0; v < nv; ++v) {
        const Part p = parts[v];
        double w = 0;
        if (p == Part::LowerTeeth || p == Part::Tongue) {
            w = 1;
        } else if (p == Part::Skin || p == Part::Lips || p == Part::MouthInside) {
            const Vec3 q = face.position(v);
            const Eigen::Vector2d q2(q.z(), q.y());
            const double side = below_sign * (dir.x() * (q2 - a).y() - dir.y() * (q2 - a).x());
            double wg = smoothstep(-0.15 * fapu.mw0, 0.2 * fapu.mw0, side);
            wg *= smoothstep(j.z() - 0.5 * fapu.mw0, j.z(), q.z());
            wg *= smoothstep(y_chin - 2.2 * fapu.mns0, y_chin - 0.6 * fapu.mns0, q.y());
            const double dsum = double(du[v]) + double(dl[v]);
            double wl = wg;
            if (du[v] < kInf && dl[v] < kInf) {
                wl = smoothstep(0.35, 0.65, du[v] / dsum);
            } else if (dl[v] < kInf) {
                wl = 1;
            } else if (du[v] < kInf) {
                wl = 0;
            }
            const double m = 1.0 - smoothstep(0.6 * fapu.mw0, 0.95 * fapu.mw0, (q - mouth).norm());
            w = wg + (wl - wg) * m;
            if (p == Part::MouthInside) {
                w = wl;
            }
            // The lip corners' height is their own FAPs' (12, 13, 59, 60: absolute
            // displacements, 0 when unsent): the jaw leaves them and fades in around them.
            w *= corner_hold(q);
        }
        if (static_cast<int>(v) == chin_vertex_) {
            w = 1;  // the jaw FAP is defined by 2.1
        }
        if (w > 1e-4) {
            influences_.push_back({static_cast<std::uint32_t>(v), static_cast<float>(w)});
        }
    }
    for (const int n : {5, 10, 11, 52, 57, 58}) {
        const auto id = fap::parse_feature_point(fap::fap_info(n).feature_point);
        const int fv = id ? face.mesh.vertex_of(*id) : -1;
        for (const auto& [v, w] : influences_) {
            if (static_cast<int>(v) == fv) {
                lip_weight_[static_cast<std::size_t>(n)] = w;
                lip_vertex_[static_cast<std::size_t>(n)] = fv;
            }
        }
    }
}

double Jaw::angle(const FapInput& in) const {
    if (!in.active(3) || chin_vertex_ < 0) {
        return 0.0;
    }
    const Vec3 axis = vec(axis_);
    const Vec3 chin = vertex(in.neutral, static_cast<std::size_t>(chin_vertex_)) - axis;
    const double rho = std::hypot(chin.y(), chin.z());
    const double drop = in.value(3) * in.fapu.mns0 / 1024.0;
    const double target = std::asin(std::clamp((chin.y() - drop) / rho, -1.0, 1.0));
    return std::clamp(std::atan2(chin.y(), chin.z()) - target, -0.6, 0.9);
}

double Jaw::without_own_drop(int fap, double amount, double angle,
                             const std::vector<float>& neutral) const {
    const float lw = lip_weight_[static_cast<std::size_t>(fap)];
    if (!(lw > 0 && angle != 0.0 && amount < 0)) {
        return amount;
    }
    const Vec3 axis = vec(axis_);
    const Vec3 p =
            vertex(neutral, static_cast<std::size_t>(lip_vertex_[static_cast<std::size_t>(fap)]));
    const double jaw_drop = p.y() - (axis + rot_x(angle * lw) * (p - axis)).y();
    return amount + std::clamp(jaw_drop, 0.0, -amount);
}

void Jaw::rotate(double angle, std::span<float> out) const {
    if (angle == 0.0) {
        return;
    }
    const Vec3 axis = vec(axis_);
    for (const auto& [v, w] : influences_) {
        rotate_about(out, v, rot_x(angle * w), axis);
    }
}

}  // namespace player::deform
