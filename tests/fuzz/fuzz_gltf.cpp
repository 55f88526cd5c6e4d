// SPDX-License-Identifier: MIT
// libFuzzer target for the glTF face reader (the feature-point map, parts, morph targets):
// any input either gives a well-formed FaceMesh or throws fap::InputError; a mesh read writes
// out (.glb and .gltf) and reads back the same.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <vector>

#include "fap/error.hpp"
#include "player/gltf_io.hpp"

namespace {

// What the deformer and renderer rely on: every per-vertex array as long as the vertex count,
// every index and feature point a vertex.
bool well_formed(const player::FaceMesh& m) {
    const std::size_t nv = m.vertex_count();
    bool ok = m.positions.size() == nv * 3 && m.normals.size() == nv * 3 &&
              (m.uvs.empty() || m.uvs.size() == nv * 2) &&
              (m.detail.empty() || m.detail.size() == nv * 2) && m.parts.size() == nv &&
              m.indices.size() % 3 == 0;
    for (const std::uint32_t i : m.indices) {
        ok = ok && i < nv;
    }
    for (const std::int32_t v : m.feature_vertex) {
        ok = ok && v >= -1 && v < static_cast<std::int64_t>(nv);
    }
    for (const auto& t : m.morph_targets) {
        ok = ok && t.deltas.size() == nv * 3;
    }
    return ok;
}

// Float fields compared as bits: a NaN read must come back as the same NaN.
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool same_mesh(const player::FaceMesh& a, const player::FaceMesh& b) {
    bool same = same_bits(a.positions, b.positions) && same_bits(a.normals, b.normals) &&
                same_bits(a.uvs, b.uvs) && same_bits(a.detail, b.detail) &&
                a.indices == b.indices && a.parts == b.parts &&
                a.feature_vertex == b.feature_vertex &&
                a.morph_targets.size() == b.morph_targets.size();
    for (std::size_t t = 0; same && t < a.morph_targets.size(); ++t) {
        same = a.morph_targets[t].name == b.morph_targets[t].name &&
               same_bits(a.morph_targets[t].deltas, b.morph_targets[t].deltas);
    }
    return same;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    player::FaceMesh mesh;
    try {
        mesh = player::parse_gltf(bytes, "fuzz");
    } catch (const fap::InputError&) {
        return 0;
    }
    if (!well_formed(mesh)) {
        __builtin_trap();
    }
    for (const bool binary : {true, false}) {
        if (!same_mesh(mesh, player::parse_gltf(player::format_gltf(mesh, binary), "fuzz-again"))) {
            __builtin_trap();
        }
    }
    return 0;
}
