// SPDX-License-Identifier: MIT
// Render level of detail (render_lod.hpp): meshoptimizer simplifies the neutral head; every vertex
// it removed is then checked in every probe deformation against the coarse triangle that now
// stands for it, and the ones that stray are held and the part simplified again.
#include "player/render_lod.hpp"

#include <meshoptimizer.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <unordered_map>
#include <utility>

#include "fap/error.hpp"

namespace player {
namespace {

constexpr std::array kSimplifiedParts{Part::Skin, Part::Hair, Part::Clothes};
constexpr int kMaxRounds = 8;

/// FAPs whose motion is not rigid with the head: all but head pitch, yaw and roll (48-50).
constexpr bool deforms(int fap) { return fap < 48 || fap > 50; }

/// Probe value per FAP, about the largest real animation files carry (the shared .fap files
/// reach 713 for open_jaw, 1242 for thrust_jaw). Eyeball rotations (23-26) are in 1e-5 rad.
constexpr double probe_value(int fap) { return fap >= 23 && fap <= 26 ? 30000.0 : 1000.0; }

/// Calls `seen(deformed)` with the deformed positions of each FAP alone at +- its probe value;
/// the head's rotations (48-50) only `with_head_turn`.
template <typename Seen>
void for_each_probe(const FaceMesh& mesh, const Deformer& deformer, bool with_head_turn,
                    Seen&& seen) {
    std::vector<float> deformed(mesh.positions.size());
    for (int fap = 3; fap <= fap::kNumFaps; ++fap) {
        if (!with_head_turn && !deforms(fap)) {
            continue;
        }
        for (const double sign : {1.0, -1.0}) {
            FapValues values{};
            values[static_cast<std::size_t>(fap)] = sign * probe_value(fap);
            deformer.apply_values(values, deformed, {});
            seen(std::as_const(deformed));
        }
    }
}

using Vec3 = Eigen::Vector3d;

Vec3 point(std::span<const float> xyz, std::size_t v) {
    return {xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]};
}

/// Barycentric weights of the point of triangle (a, b, c) closest to p (Ericson, Real-Time
/// Collision Detection, 5.1.5), and its squared distance.
std::pair<Vec3, double> closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                            const Vec3& c) {
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    Vec3 w;
    if (d1 <= 0 && d2 <= 0) {
        w = {1, 0, 0};
    } else {
        const Vec3 bp = p - b;
        const double d3 = ab.dot(bp), d4 = ac.dot(bp);
        const Vec3 cp = p - c;
        const double d5 = ab.dot(cp), d6 = ac.dot(cp);
        const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
        if (d3 >= 0 && d4 <= d3) {
            w = {0, 1, 0};
        } else if (d6 >= 0 && d5 <= d6) {
            w = {0, 0, 1};
        } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
            const double t = d1 / (d1 - d3);
            w = {1 - t, t, 0};
        } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
            const double t = d2 / (d2 - d6);
            w = {1 - t, 0, t};
        } else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
            const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
            w = {0, 1 - t, t};
        } else {
            const double denom = 1.0 / (va + vb + vc);
            w = {va * denom, vb * denom, vc * denom};
        }
    }
    return {w, (w[0] * a + w[1] * b + w[2] * c - p).squaredNorm()};
}

/// The triangles of a simplified subset in a uniform grid, to find the one nearest a point.
class TriangleGrid {
public:
    TriangleGrid(std::span<const float> positions, std::span<const std::uint32_t> triangles,
                 double cell)
        : positions_(positions), triangles_(triangles), cell_(cell) {
        for (std::size_t t = 0; t + 2 < triangles.size(); t += 3) {
            Eigen::AlignedBox3d box;
            for (std::size_t k = 0; k < 3; ++k) {
                box.extend(point(positions, triangles[t + k]));
            }
            const auto lo = key_of(box.min()), hi = key_of(box.max());
            for (auto x = lo[0]; x <= hi[0]; ++x) {
                for (auto y = lo[1]; y <= hi[1]; ++y) {
                    for (auto z = lo[2]; z <= hi[2]; ++z) {
                        cells_[pack(Key{x, y, z})].push_back(static_cast<std::uint32_t>(t));
                    }
                }
            }
        }
    }

    /// First index of the nearest triangle and the barycentric weights of the closest point;
    /// searches the point's cell and its neighbours (removed vertices lie within a coarse
    /// triangle's size of their stand-in), wider if those are empty.
    [[nodiscard]] std::optional<std::pair<std::uint32_t, Vec3>> nearest(const Vec3& p) const {
        const auto c = key_of(p);
        for (int reach = 1; reach <= 4; ++reach) {
            double best = std::numeric_limits<double>::infinity();
            std::optional<std::pair<std::uint32_t, Vec3>> found;
            for (int dx = -reach; dx <= reach; ++dx) {
                for (int dy = -reach; dy <= reach; ++dy) {
                    for (int dz = -reach; dz <= reach; ++dz) {
                        const auto it = cells_.find(pack(Key{c[0] + dx, c[1] + dy, c[2] + dz}));
                        if (it == cells_.end()) {
                            continue;
                        }
                        for (const std::uint32_t t : it->second) {
                            const auto [w, d2] =
                                    closest_on_triangle(p, point(positions_, triangles_[t]),
                                                        point(positions_, triangles_[t + 1]),
                                                        point(positions_, triangles_[t + 2]));
                            if (d2 < best) {
                                best = d2;
                                found = std::pair{t, w};
                            }
                        }
                    }
                }
            }
            if (found) {
                return found;
            }
        }
        return std::nullopt;
    }

private:
    using Key = std::array<int, 3>;
    [[nodiscard]] Key key_of(const Vec3& p) const {
        return {static_cast<int>(std::floor(p.x() / cell_)),
                static_cast<int>(std::floor(p.y() / cell_)),
                static_cast<int>(std::floor(p.z() / cell_))};
    }
    static std::uint64_t pack(const Key& k) {
        const auto u = [](int v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1fffff; };
        return u(k[0]) | (u(k[1]) << 21) | (u(k[2]) << 42);
    }

    std::span<const float> positions_;
    std::span<const std::uint32_t> triangles_;
    double cell_;
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

/// A per-vertex quantity the picture depends on, and how far it may stray.
struct Field {
    std::vector<float> values;
    std::size_t dims = 0;
    double tolerance = 0;
};

/// Everything simplification must carry: the motion of every bending FAP at its probe value and of
/// every morph target (metres), and the painted hair and brow fields.
std::vector<Field> fields_to_keep(const FaceMesh& mesh, const Deformer& deformer,
                                  const RenderLodOptions& options) {
    std::vector<Field> fields;
    for_each_probe(mesh, deformer, false, [&](const std::vector<float>& deformed) {
        Field motion{std::vector<float>(deformed.size()), 3, options.bend_m};
        bool moves = false;
        for (std::size_t i = 0; i < deformed.size(); ++i) {
            motion.values[i] = deformed[i] - mesh.positions[i];
            moves = moves || motion.values[i] != 0.f;
        }
        if (moves) {
            fields.push_back(std::move(motion));
        }
    });
    for (const MorphTarget& target : mesh.morph_targets) {
        if (target.deltas.size() == mesh.positions.size()) {
            fields.push_back({target.deltas, 3, options.bend_m});
        }
    }
    if (!mesh.detail.empty()) {
        fields.push_back({mesh.detail, 2, 0.03});  // of a smoothstep window 0.36 wide
    }
    for (const LodField& extra : options.fields) {
        FAP_REQUIRE(extra.dims > 0 && extra.values.size() == extra.dims * mesh.vertex_count(),
                    "LOD field needs " << extra.dims << " values per vertex ("
                                       << mesh.vertex_count() << " vertices), got "
                                       << extra.values.size());
        fields.push_back({{extra.values.begin(), extra.values.end()}, extra.dims, extra.tolerance});
    }
    return fields;
}

/// How far field `f` at vertex v departs from its interpolation over triangle (a, b, c) with
/// weights w, the worst component.
double departure(const Field& f, std::size_t v, std::array<std::uint32_t, 3> abc, const Vec3& w) {
    double worst = 0;
    for (std::size_t k = 0; k < f.dims; ++k) {
        double interpolated = 0;
        for (std::size_t j = 0; j < 3; ++j) {
            interpolated += w[static_cast<Eigen::Index>(j)] * f.values[f.dims * abc[j] + k];
        }
        worst = std::max(worst, std::abs(f.values[f.dims * v + k] - interpolated));
    }
    return worst;
}

/// Simplifies one part's triangles (all three vertices free) with meshoptimizer, border locked.
std::vector<std::uint32_t> simplify(std::span<const std::uint32_t> subset,
                                    std::span<const float> positions, float relative_error) {
    std::vector<std::uint32_t> out(subset.size());
    out.resize(meshopt_simplify(out.data(), subset.data(), subset.size(), positions.data(),
                                positions.size() / 3, 3 * sizeof(float), 0, relative_error,
                                meshopt_SimplifyLockBorder, nullptr));
    return out;
}

}  // namespace

std::vector<LodField> photo_lod_fields(const TextureBinding& photo) {
    FAP_REQUIRE(photo.width > 0 && photo.height > 0,
                "photo needs pixels, got " << photo.width << "x" << photo.height);
    return {{photo.uvs, 2, 0.5 / std::max(photo.width, photo.height)}, {photo.weights, 1, 0.25}};
}

std::vector<std::uint32_t> render_lod_indices(const FaceMesh& neutral, const Deformer& deformer,
                                              const RenderLodOptions& options,
                                              RenderLodStats* stats) {
    const std::size_t n = neutral.vertex_count();
    FAP_REQUIRE(deformer.vertex_count() == n,
                "deformer has " << deformer.vertex_count() << " vertices, the mesh " << n);
    FAP_REQUIRE(neutral.parts.size() == n && neutral.indices.size() % 3 == 0,
                "mesh needs one part per vertex and whole triangles");
    const std::vector<Field> fields = fields_to_keep(neutral, deformer, options);
    const std::span<const float> positions = neutral.positions;
    const float scale = meshopt_simplifyScale(positions.data(), n, 3 * sizeof(float));
    const float relative_error = scale > 0.f ? options.max_error_m / scale : 0.f;

    std::vector<bool> free(n, true);
    for (const std::int32_t v : neutral.feature_vertex) {
        if (v >= 0 && static_cast<std::size_t>(v) < n) {
            free[static_cast<std::size_t>(v)] = false;
        }
    }
    const auto& idx = neutral.indices;
    std::vector<std::uint32_t> result;
    for (int round = 0;; ++round) {
        // Triangles of one simplified part with all three vertices free form that part's subset;
        // everything else is drawn as it is.
        std::array<std::vector<std::uint32_t>, kSimplifiedParts.size()> subsets;
        result.clear();
        for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
            const Part part = neutral.parts[idx[t]];
            const auto slot = std::find(kSimplifiedParts.begin(), kSimplifiedParts.end(), part);
            bool simplified = slot != kSimplifiedParts.end();
            for (std::size_t k = 0; k < 3 && simplified; ++k) {
                simplified = free[idx[t + k]] && neutral.parts[idx[t + k]] == part;
            }
            auto& dst = simplified
                                ? subsets[static_cast<std::size_t>(slot - kSimplifiedParts.begin())]
                                : result;
            dst.insert(dst.end(), idx.begin() + static_cast<std::ptrdiff_t>(t),
                       idx.begin() + static_cast<std::ptrdiff_t>(t + 3));
        }
        // Each removed vertex against the coarse triangle nearest it, in every field.
        bool all_kept = true;
        for (const auto& subset : subsets) {
            if (subset.empty()) {
                continue;
            }
            const std::vector<std::uint32_t> coarse = simplify(subset, positions, relative_error);
            std::vector<bool> seen(n, false);  // still drawn, or already checked
            for (const std::uint32_t v : coarse) {
                seen[v] = true;
            }
            const TriangleGrid grid(positions, coarse, 0.01);
            for (const std::uint32_t v : subset) {
                if (seen[v]) {
                    continue;
                }
                seen[v] = true;
                const auto hit = grid.nearest(point(positions, v));
                bool strays = !hit;
                for (std::size_t f = 0; f < fields.size() && !strays; ++f) {
                    const std::uint32_t t = hit->first;
                    strays = departure(fields[f], v, {coarse[t], coarse[t + 1], coarse[t + 2]},
                                       hit->second) > fields[f].tolerance;
                }
                if (strays) {
                    free[v] = false;
                    all_kept = false;
                }
            }
            result.insert(result.end(), coarse.begin(), coarse.end());
        }
        if (all_kept || round + 1 == kMaxRounds) {
            if (!all_kept) {  // still straying after the last round: draw everything
                result = idx;
            }
            break;
        }
    }
    std::vector<std::uint32_t> ordered(result.size());
    meshopt_optimizeVertexCache(ordered.data(), result.data(), result.size(), n);
    if (stats != nullptr) {
        stats->triangles_before = idx.size() / 3;
        stats->triangles_after = ordered.size() / 3;
        std::vector<bool> drawn(n, false), drawn_before(n, false);
        for (const std::uint32_t v : ordered) {
            drawn[v] = true;
        }
        for (const std::uint32_t v : idx) {
            drawn_before[v] = true;
        }
        stats->removed_vertices = 0;
        for (std::size_t v = 0; v < n; ++v) {
            stats->removed_vertices += drawn_before[v] && !drawn[v] ? 1 : 0;
        }
    }
    return ordered;
}

DrawLists split_still(const FaceMesh& neutral, const Deformer& deformer,
                      std::span<const std::uint32_t> triangles) {
    const std::size_t n = neutral.vertex_count();
    FAP_REQUIRE(deformer.vertex_count() == n,
                "deformer has " << deformer.vertex_count() << " vertices, the mesh " << n);
    FAP_REQUIRE(triangles.size() % 3 == 0, "whole triangles, got " << triangles.size());
    std::vector<bool> moves(n, false);
    for_each_probe(neutral, deformer, true, [&](const std::vector<float>& deformed) {
        for (std::size_t i = 0; i < deformed.size(); ++i) {
            if (deformed[i] != neutral.positions[i]) {
                moves[i / 3] = true;
            }
        }
    });
    for (const MorphTarget& target : neutral.morph_targets) {
        for (std::size_t i = 0; i < target.deltas.size() && i / 3 < n; ++i) {
            if (target.deltas[i] != 0.f) {
                moves[i / 3] = true;
            }
        }
    }
    DrawLists lists;
    for (std::size_t t = 0; t + 2 < triangles.size(); t += 3) {
        FAP_REQUIRE(triangles[t] < n && triangles[t + 1] < n && triangles[t + 2] < n,
                    "triangle " << t / 3 << " indexes past " << n << " vertices");
        const bool still =
                !moves[triangles[t]] && !moves[triangles[t + 1]] && !moves[triangles[t + 2]];
        auto& dst = still ? lists.still : lists.moving;
        dst.insert(dst.end(), triangles.begin() + static_cast<std::ptrdiff_t>(t),
                   triangles.begin() + static_cast<std::ptrdiff_t>(t + 3));
    }
    return lists;
}

DrawLists make_draw_lists(const FaceMesh& neutral, const Deformer& deformer,
                          const std::optional<TextureBinding>& photo, bool simplified) {
    if (!simplified) {
        return split_still(neutral, deformer, neutral.indices);
    }
    RenderLodOptions options;
    if (photo) {
        options.fields = photo_lod_fields(*photo);
    }
    return split_still(neutral, deformer, render_lod_indices(neutral, deformer, options));
}

}  // namespace player
