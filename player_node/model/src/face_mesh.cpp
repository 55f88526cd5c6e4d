// SPDX-License-Identifier: MIT
// FaceMesh helpers: feature point lookup, part names and vertex normals.
#include "player/face_mesh.hpp"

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
