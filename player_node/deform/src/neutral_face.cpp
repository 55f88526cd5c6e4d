// SPDX-License-Identifier: MIT
// The neutral face's checks and edge graph, and geodesic distances over it.
#include "neutral_face.hpp"

#include <queue>
#include <utility>

#include "fap/error.hpp"

namespace player::deform {
namespace {

Graph build_graph(const std::vector<float>& pos, const std::vector<std::uint32_t>& idx) {
    const std::size_t nv = pos.size() / 3;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
    edges.reserve(idx.size() * 2);
    for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = idx[t + static_cast<std::size_t>(k)];
            const std::uint32_t b = idx[t + static_cast<std::size_t>((k + 1) % 3)];
            edges.emplace_back(a, b);
            edges.emplace_back(b, a);
        }
    }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    Graph g;
    g.offset.assign(nv + 1, 0);
    for (const auto& e : edges) {
        ++g.offset[e.first + 1];
    }
    for (std::size_t i = 0; i < nv; ++i) {
        g.offset[i + 1] += g.offset[i];
    }
    g.next.resize(edges.size());
    g.length.resize(edges.size());
    for (std::size_t i = 0; i < edges.size(); ++i) {
        const auto [a, b] = edges[i];
        g.next[i] = b;
        const float dx = pos[a * 3] - pos[b * 3], dy = pos[a * 3 + 1] - pos[b * 3 + 1],
                    dz = pos[a * 3 + 2] - pos[b * 3 + 2];
        g.length[i] = std::sqrt(dx * dx + dy * dy + dz * dz);
    }
    return g;
}

std::size_t checked_vertex_count(const FaceMesh& mesh) {
    const std::size_t nv = mesh.vertex_count();
    FAP_REQUIRE(mesh.positions.size() == nv * 3 && mesh.parts.size() == nv,
                "FaceMesh needs 3 floats and 1 part per vertex (positions "
                        << mesh.positions.size() << ", parts " << mesh.parts.size() << ")");
    FAP_REQUIRE(mesh.indices.size() % 3 == 0, "indices must be triangles");
    for (const auto i : mesh.indices) {
        FAP_REQUIRE(i < nv, "index " << i << " out of range (" << nv << " vertices)");
    }
    return nv;
}

}  // namespace

NeutralFace::NeutralFace(const FaceMesh& m)
    : mesh(m),
      positions(m.positions),
      parts(m.parts),
      vertex_count(checked_vertex_count(m)),
      fapu(fap::Fapu::from_neutral(m.feature_points())),
      graph(build_graph(m.positions, m.indices)) {}

int NeutralFace::feature_vertex(const char* id) const {
    const std::int32_t v = mesh.vertex_of(fap::fp(id));
    return v < static_cast<std::int32_t>(vertex_count) ? v : -1;
}

Vec3 NeutralFace::feature_position(const char* id) const {
    return position(static_cast<std::size_t>(feature_vertex(id)));
}

std::vector<float> geodesic(const Graph& g, const std::vector<Part>& parts,
                            const std::vector<std::uint32_t>& sources, double dmax,
                            PartMask allowed) {
    std::vector<float> dist(parts.size(), kInf);
    using Item = std::pair<float, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    for (const auto s : sources) {
        dist[s] = 0.0f;
        queue.emplace(0.0f, s);
    }
    while (!queue.empty()) {
        const auto [d, v] = queue.top();
        queue.pop();
        if (d > dist[v]) {
            continue;
        }
        for (std::uint32_t e = g.offset[v]; e < g.offset[v + 1]; ++e) {
            const std::uint32_t w = g.next[e];
            const float nd = d + g.length[e];
            if (nd < dist[w] && nd <= dmax && (bit(parts[w]) & allowed) != 0) {
                dist[w] = nd;
                queue.emplace(nd, w);
            }
        }
    }
    return dist;
}

}  // namespace player::deform
