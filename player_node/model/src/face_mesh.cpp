// SPDX-License-Identifier: MIT
// FaceMesh helpers: feature point lookup, eyeball spheres, part names and vertex normals.
#include "player/face_mesh.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace player {
namespace {

constexpr std::array<std::string_view, kNumParts> kPartNames = {
        "Skin",          "Lips",         "MouthInside",   "UpperTeeth",   "LowerTeeth",
        "Tongue",        "LeftEyeWhite", "RightEyeWhite", "LeftIris",     "RightIris",
        "LeftPupil",     "RightPupil",   "UpperLeftLid",  "LowerLeftLid", "UpperRightLid",
        "LowerRightLid", "Brow",         "Hair",          "Clothes",      "EyeSockets"};

}  // namespace

fap::FeaturePointSet FaceMesh::feature_points() const {
    fap::FeaturePointSet set;
    const auto infos = fap::feature_points();
    const auto n = static_cast<std::int64_t>(vertex_count());
    for (std::size_t i = 0; i < infos.size(); ++i) {
        const std::int32_t v = feature_vertex[i];
        if (v < 0 || v >= n) {
            continue;
        }
        const auto k = static_cast<std::size_t>(v) * 3;
        set.set(infos[i].id, fap::Vec3{positions[k], positions[k + 1], positions[k + 2]});
    }
    return set;
}

std::int32_t FaceMesh::vertex_of(fap::FeaturePointId id) const {
    const auto idx = fap::feature_point_index(id);
    return idx ? feature_vertex[static_cast<std::size_t>(*idx)] : -1;
}

std::optional<Sphere> eyeball_sphere(const FaceMesh& mesh, bool left) {
    // |p|^2 = 2 c.p + (r^2 - |c|^2): linear in c and the last term.
    std::vector<Eigen::Vector4d> rows;
    std::vector<double> rhs;
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
        if (is_eyeball(mesh.parts[v], left)) {
            const Eigen::Vector3d p(mesh.positions[3 * v], mesh.positions[3 * v + 1],
                                    mesh.positions[3 * v + 2]);
            rows.emplace_back(2 * p.x(), 2 * p.y(), 2 * p.z(), 1.0);
            rhs.push_back(p.squaredNorm());
        }
    }
    if (rows.size() < 10) {
        return std::nullopt;
    }
    Eigen::MatrixXd a(static_cast<Eigen::Index>(rows.size()), 4);
    for (std::size_t i = 0; i < rows.size(); ++i) {
        a.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
    }
    const Eigen::Vector4d s = a.colPivHouseholderQr().solve(
            Eigen::Map<const Eigen::VectorXd>(rhs.data(), static_cast<Eigen::Index>(rhs.size())));
    const double r2 = s(3) + s.head<3>().squaredNorm();
    if (!s.allFinite() || !(r2 > 0)) {
        return std::nullopt;
    }
    return Sphere{{s(0), s(1), s(2)}, std::sqrt(r2)};
}

std::string_view part_name(Part part) {
    const auto i = static_cast<std::size_t>(part);
    return i < kPartNames.size() ? kPartNames[i] : std::string_view("Unknown");
}

std::optional<Part> parse_part(std::string_view name) {
    for (std::size_t i = 0; i < kPartNames.size(); ++i) {
        if (kPartNames[i] == name) {
            return static_cast<Part>(i);
        }
    }
    return std::nullopt;
}

void compute_normals(std::span<const float> positions, std::span<const std::uint32_t> indices,
                     std::span<float> normals) {
    for (float& n : normals) {
        n = 0.0f;
    }
    for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
        const std::size_t a = indices[t] * 3u, b = indices[t + 1] * 3u, c = indices[t + 2] * 3u;
        const float ux = positions[b] - positions[a], uy = positions[b + 1] - positions[a + 1],
                    uz = positions[b + 2] - positions[a + 2];
        const float vx = positions[c] - positions[a], vy = positions[c + 1] - positions[a + 1],
                    vz = positions[c + 2] - positions[a + 2];
        // The unnormalised cross product weights each face by its area.
        const float nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
        for (const std::size_t k : {a, b, c}) {
            normals[k] += nx;
            normals[k + 1] += ny;
            normals[k + 2] += nz;
        }
    }
    for (std::size_t k = 0; k + 2 < normals.size(); k += 3) {
        const float len = std::sqrt(normals[k] * normals[k] + normals[k + 1] * normals[k + 1] +
                                    normals[k + 2] * normals[k + 2]);
        if (len > 1e-20f) {
            normals[k] /= len;
            normals[k + 1] /= len;
            normals[k + 2] /= len;
        } else {
            normals[k] = 0.0f;
            normals[k + 1] = 0.0f;
            normals[k + 2] = 1.0f;
        }
    }
}

}  // namespace player
