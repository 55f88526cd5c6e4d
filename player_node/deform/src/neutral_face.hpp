// SPDX-License-Identifier: MIT
// What the Deformer's mechanisms share: mesh geometry helpers, the neutral face they are built
// from and the frame values they are applied with. Private to player_deform.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include "fap/fapu.hpp"
#include "player/deformer.hpp"
#include "player/face_mesh.hpp"

namespace player::deform {

using Vec3 = Eigen::Vector3d;
inline constexpr float kInf = std::numeric_limits<float>::infinity();
inline constexpr double kPi = std::numbers::pi;

inline double smoothstep(double e0, double e1, double x) {
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3 - 2 * t);
}
inline double raised_cosine(double d, double dmax) {
    return d >= dmax ? 0.0 : 0.5 * (1.0 + std::cos(kPi * d / dmax));
}

using PartMask = std::uint32_t;
constexpr PartMask bit(Part p) { return PartMask{1} << static_cast<unsigned>(p); }
inline constexpr PartMask kLipArea = bit(Part::Skin) | bit(Part::Lips) | bit(Part::MouthInside);

/// A vertex a mechanism moves, and how much of the motion it takes.
struct Influence {
    std::uint32_t vertex;
    float weight;
};

/// Vertex adjacency with edge lengths (CSR).
struct Graph {
    std::vector<std::uint32_t> offset, next;
    std::vector<float> length;
};

/// Multi-source geodesic (edge-path) distances up to `dmax` over vertices whose part is in
/// `allowed` (sources always count). Unreached vertices stay at infinity.
[[nodiscard]] std::vector<float> geodesic(const Graph& g, const std::vector<Part>& parts,
                                          const std::vector<std::uint32_t>& sources, double dmax,
                                          PartMask allowed);

inline Vec3 vertex(const std::vector<float>& pos, std::size_t v) {
    return {pos[v * 3], pos[v * 3 + 1], pos[v * 3 + 2]};
}

inline void rotate_about(std::span<float> out, std::uint32_t v, const Eigen::Matrix3d& r,
                         const Vec3& c) {
    const std::size_t k = v * 3u;
    const Vec3 p(out[k], out[k + 1], out[k + 2]);
    const Vec3 q = c + r * (p - c);
    out[k] = static_cast<float>(q.x());
    out[k + 1] = static_cast<float>(q.y());
    out[k + 2] = static_cast<float>(q.z());
}

inline Eigen::Matrix3d rot_x(double a) {
    return Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix();
}

/// Elevation of p about an x-parallel axis through c (positive up, 0 straight ahead).
inline double elevation(const Vec3& p, const Vec3& c) {
    return std::atan2(p.y() - c.y(), p.z() - c.z());
}

inline std::array<double, 3> arr(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
inline Vec3 vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

/// The neutral face every mechanism is built from: the checked mesh, its FAPU and edge graph.
struct NeutralFace {
    /// FAP_REQUIRE-fails on an inconsistent mesh; throws fap::InputError (Fapu::from_neutral)
    /// when the FAPU feature points are missing or degenerate.
    explicit NeutralFace(const FaceMesh& mesh);

    const FaceMesh& mesh;
    const std::vector<float>& positions;
    const std::vector<Part>& parts;
    std::size_t vertex_count;
    fap::Fapu fapu;
    Graph graph;

    /// Vertex of feature point `id` ("3.5"), -1 when the mesh does not map it.
    [[nodiscard]] int feature_vertex(const char* id) const;
    /// Neutral position of feature point `id`; only for a point feature_vertex() finds.
    [[nodiscard]] Vec3 feature_position(const char* id) const;
    [[nodiscard]] Vec3 position(std::size_t v) const { return vertex(positions, v); }
};

/// A weight that leaves the neighbourhood of some feature points still: 0 within `held` of the
/// nearest of them (those the mesh maps), 1 beyond `fade`, smooth between; 1 everywhere when the
/// mesh maps none.
class FadeNear {
public:
    FadeNear(const NeutralFace& face, std::initializer_list<const char*> ids, double held,
             double fade)
        : held_(held), fade_(fade) {
        for (const char* id : ids) {
            if (face.feature_vertex(id) >= 0) {
                points_.push_back(face.feature_position(id));
            }
        }
    }
    [[nodiscard]] double operator()(const Vec3& q) const {
        double d = kInf;
        for (const Vec3& c : points_) {
            d = std::min(d, (q - c).norm());
        }
        return smoothstep(held_, fade_, d);
    }

private:
    std::vector<Vec3> points_;
    double held_;
    double fade_;
};

/// A frame's values as the mechanisms read them: a non-finite value counts as 0, and a FAP that
/// drives a morph target (by_morph) moves nothing else.
struct FapInput {
    const std::vector<float>& neutral;
    const fap::Fapu& fapu;
    const FapValues& values;
    std::array<bool, fap::kNumFaps + 1> by_morph{};

    [[nodiscard]] double value(int n) const {
        const double v = values[static_cast<std::size_t>(n)];
        return std::isfinite(v) ? v : 0.0;
    }
    [[nodiscard]] bool active(int n) const {
        return value(n) != 0.0 && !by_morph[static_cast<std::size_t>(n)];
    }
};

}  // namespace player::deform
