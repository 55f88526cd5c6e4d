// SPDX-License-Identifier: MIT
// What the player's model, deform and asset tests share: the default head, its deformer, and
// small geometry helpers.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "fap/fap_frame.hpp"
#include "fap/feature_points.hpp"
#include "player/deformer.hpp"
#include "player/face_mesh.hpp"
#include "player/head_model.hpp"

namespace player_test {

using player::Deformer;
using player::FaceMesh;
using player::Part;

inline const FaceMesh& head() {
    static const FaceMesh kHead = player::make_default_head();
    return kHead;
}
inline const Deformer& deformer() {
    static const Deformer kDeformer(head());
    return kDeformer;
}

inline fap::Vec3 fp_of(const fap::FeaturePointSet& s, const char* id) { return s.at(fap::fp(id)); }
inline double dist(fap::Vec3 a, fap::Vec3 b) { return std::hypot(a.x - b.x, a.y - b.y, a.z - b.z); }

inline fap::FapFrame frame_with(std::initializer_list<std::pair<int, int>> faps) {
    fap::FapFrame f;
    for (const auto& [n, v] : faps) {
        f.set(n, v);
    }
    return f;
}

inline std::vector<float> deform(const fap::FapFrame& f, std::vector<float>* normals = nullptr) {
    std::vector<float> pos(head().positions.size()), nrm(head().positions.size());
    deformer().apply(f, pos, nrm);
    if (normals != nullptr) {
        *normals = nrm;
    }
    return pos;
}

inline double max_displacement(const std::vector<float>& pos) {
    double m = 0;
    for (std::size_t i = 0; i + 2 < pos.size(); i += 3) {
        m = std::max(m, double(std::hypot(pos[i] - head().positions[i],
                                          pos[i + 1] - head().positions[i + 1],
                                          pos[i + 2] - head().positions[i + 2])));
    }
    return m;
}

inline std::filesystem::path temp_path(const std::string& name) {
    return std::filesystem::temp_directory_path() /
           ("fapcast_test_" + std::to_string(::getpid()) + "_" + name);
}

}  // namespace player_test
