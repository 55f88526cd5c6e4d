// SPDX-License-Identifier: MIT
// Eyelid membership, closing angles from the lid margins, and the lid rotation.
#include "deform_lids.hpp"

namespace player::deform {
namespace {

/// A closed lid's skin stands this far outside the eyeball's outermost vertex (a real lid's
/// thickness is about a tenth of the eyeball's radius).
constexpr double kLidClearance = 1.06;

/// Boundary vertices (on an edge of one triangle): the lid margins of an eye opening.
std::vector<std::uint8_t> boundary_vertices(const std::vector<std::uint32_t>& indices,
                                            std::size_t nv) {
    std::vector<std::uint8_t> boundary(nv, 0);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
    for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
        for (int k = 0; k < 3; ++k) {
            auto a = indices[t + static_cast<std::size_t>(k)],
                 b = indices[t + static_cast<std::size_t>((k + 1) % 3)];
            edges.emplace_back(std::min(a, b), std::max(a, b));
        }
    }
    std::sort(edges.begin(), edges.end());
    for (std::size_t i = 0; i < edges.size();) {
        std::size_t j = i;
        while (j < edges.size() && edges[j] == edges[i]) {
            ++j;
        }
        if (j - i == 1) {
            boundary[edges[i].first] = boundary[edges[i].second] = 1;
        }
        i = j;
    }
    return boundary;
}

/// The margin's elevation at x (margin sorted by x; held flat beyond its ends), NaN when it
/// has fewer than 2 points.
double margin_elevation_at(const std::vector<std::pair<double, double>>& margin, double x) {
    if (margin.size() < 2) {
        return std::numeric_limits<double>::quiet_NaN();
    }
    if (x <= margin.front().first) {
        return margin.front().second;
    }
    if (x >= margin.back().first) {
        return margin.back().second;
    }
    const auto it = std::lower_bound(margin.begin(), margin.end(), std::pair{x, -1e9});
    const auto& b = *it;
    const auto& a = *(it - 1);
    const double t = (x - a.first) / std::max(b.first - a.first, 1e-12);
    return a.second + t * (b.second - a.second);
}

/// Per-vertex closing angles of `lid` (its members' rotation that meets `facing_margin`),
/// fading from the lid margin (the boundary members) over the lid.
std::vector<LidVertex> closing_angles(const NeutralFace& face, const Lid& lid,
                                      const std::vector<std::uint32_t>& members,
                                      const std::vector<std::pair<double, double>>& facing_margin,
                                      const std::vector<std::uint8_t>& boundary) {
    const auto& parts = face.parts;
    const auto& neutral = face.positions;
    std::vector<LidVertex> vertices;
    const Vec3 c = vec(lid.centre);
    const double fp_full =
            elevation(vertex(neutral, static_cast<std::size_t>(lid.feature_vertex)), c) -
            elevation(vertex(neutral, static_cast<std::size_t>(lid.opposite_vertex)), c);
    std::vector<std::uint32_t> margin_v;
    for (const auto v : members) {
        if (boundary[v]) {
            margin_v.push_back(v);
        }
    }
    if (margin_v.empty()) {
        margin_v.push_back(static_cast<std::uint32_t>(lid.feature_vertex));
    }
    PartMask mask = 0;
    for (const auto v : members) {
        mask |= bit(parts[v]);
    }
    const auto dist = geodesic(face.graph, parts, margin_v, 2.0 * face.fapu.irisd0, mask);
    double dmax = 0;
    for (const auto v : members) {
        if (dist[v] < kInf) {
            dmax = std::max(dmax, double(dist[v]));
        }
    }
    dmax = std::max(dmax * 1.15, 1e-6);
    for (const auto v : members) {
        const Vec3 p = vertex(neutral, v);
        // Closing angle of the margin at this x (the facing margin's elevation there).
        double full = fp_full;
        const double oe = margin_elevation_at(facing_margin, p.x());
        double nearest = 1e9;
        std::uint32_t mv = margin_v.front();
        for (const auto m : margin_v) {
            const double dx = std::abs(vertex(neutral, m).x() - p.x());
            if (dx < nearest) {
                nearest = dx;
                mv = m;
            }
        }
        if (!std::isnan(oe)) {
            full = elevation(vertex(neutral, mv), c) -
                   margin_elevation_at(facing_margin, vertex(neutral, mv).x());
        }
        if (full * lid.sign < 0) {
            full = 0;
        }
        const double w = dist[v] < kInf ? raised_cosine(dist[v], dmax) : 0.0;
        if (w * std::abs(full) > 1e-6) {
            vertices.push_back({v, static_cast<float>(full * w)});
        }
    }
    return vertices;
}

}  // namespace

Lids::Lids(const NeutralFace& face, const Eyes& eyes) {
    const fap::Fapu& fapu = face.fapu;
    const auto& parts = face.parts;
    const auto& neutral = face.positions;
    const std::size_t nv = face.vertex_count;
    const std::vector<std::uint8_t> boundary = boundary_vertices(face.mesh.indices, nv);
    const std::array<const char*, 4> lid_fp{"3.1", "3.2", "3.3", "3.4"};
    const std::array<Part, 4> lid_part{Part::UpperLeftLid, Part::UpperRightLid, Part::LowerLeftLid,
                                       Part::LowerRightLid};
    std::array<std::vector<std::pair<double, double>>, 4> margin;  // (x, elevation) per lid
    std::array<std::vector<std::uint32_t>, 4> members;
    for (std::size_t l = 0; l < 4; ++l) {
        Lid& lid = lids_[l];
        lid.fap = 19 + static_cast<int>(l);  // 19 t_l, 20 t_r, 21 b_l, 22 b_r
        lid.sign = l < 2 ? 1.0 : -1.0;
        lid.feature_vertex = face.feature_vertex(lid_fp[l]);
        lid.opposite_vertex = face.feature_vertex(lid_fp[(l + 2) % 4]);
        const Vec3 c = vec(eyes.eye(l % 2).centre);
        lid.centre = arr(c);
        const bool has_part = std::find(parts.begin(), parts.end(), lid_part[l]) != parts.end();
        if (has_part) {
            for (std::size_t v = 0; v < nv; ++v) {
                if (parts[v] == lid_part[l]) {
                    members[l].push_back(static_cast<std::uint32_t>(v));
                }
            }
        } else if (lid.feature_vertex >= 0) {
            const auto d =
                    geodesic(face.graph, parts, {static_cast<std::uint32_t>(lid.feature_vertex)},
                             0.9 * fapu.irisd0, bit(Part::Skin));
            const double y0 = c.y();
            for (std::size_t v = 0; v < nv; ++v) {
                if (d[v] < kInf && (vertex(neutral, v).y() - y0) * lid.sign > 0) {
                    members[l].push_back(static_cast<std::uint32_t>(v));
                }
            }
        }
        for (const auto v : members[l]) {
            if (boundary[v]) {
                const Vec3 p = vertex(neutral, v);
                margin[l].emplace_back(p.x(), elevation(p, c));
            }
        }
        std::sort(margin[l].begin(), margin[l].end());
    }
    for (std::size_t l = 0; l < 4; ++l) {
        Lid& lid = lids_[l];
        if (lid.feature_vertex < 0 || lid.opposite_vertex < 0 || members[l].empty()) {
            continue;
        }
        lid.vertices = closing_angles(face, lid, members[l], margin[(l + 2) % 4], boundary);
        double eyeball_radius = 0;
        for (const auto v : eyes.eye(l % 2).vertices) {
            eyeball_radius =
                    std::max(eyeball_radius, (vertex(neutral, v) - vec(lid.centre)).norm());
        }
        lid.clear_radius = kLidClearance * eyeball_radius;
    }
}

void Lids::apply(const FapInput& in, std::span<float> out) const {
    const auto& neutral = in.neutral;
    for (const Lid& lid : lids_) {
        if (!in.active(lid.fap) || lid.vertices.empty()) {
            continue;
        }
        const Vec3 c = vec(lid.centre);
        const Vec3 p = vertex(neutral, static_cast<std::size_t>(lid.feature_vertex));
        const double rho = std::hypot(p.y() - c.y(), p.z() - c.z());
        const double y_target = p.y() - lid.sign * in.value(lid.fap) * in.fapu.irisd0 / 1024.0;
        const double full =
                elevation(p, c) -
                elevation(vertex(neutral, static_cast<std::size_t>(lid.opposite_vertex)), c);
        // The share of the full closing turn that brings the feature point to its height, on a
        // lid `radius_scale` times further out than at rest.
        const auto closing = [&](double radius_scale) {
            const double target =
                    std::asin(std::clamp((y_target - c.y()) / (rho * radius_scale), -1.0, 1.0));
            const double needed = elevation(p, c) - target;
            return std::abs(full) > 1e-9 ? std::clamp(needed / full, -1.5, 1.0) : 0.0;
        };
        const double r_feature = (p - c).norm();
        const auto lifted_scale = [&](double r, double f) {
            return r < lid.clear_radius && r > 1e-12
                           ? (r + std::clamp(f, 0.0, 1.0) * (lid.clear_radius - r)) / r
                           : 1.0;
        };
        double f = closing(1.0);
        for (int i = 0; i < 2; ++i) {  // the lift moves the feature point's height: aim again
            f = closing(lifted_scale(r_feature, f));
        }
        for (const auto& lv : lid.vertices) {
            rotate_about(out, lv.vertex, rot_x(f * lv.full_angle), c);
            const std::size_t k = lv.vertex * 3u;
            const Vec3 q(out[k], out[k + 1], out[k + 2]);
            const Vec3 lifted = c + (q - c) * lifted_scale((q - c).norm(), f);
            out[k] = static_cast<float>(lifted.x());
            out[k + 1] = static_cast<float>(lifted.y());
            out[k + 2] = static_cast<float>(lifted.z());
        }
    }
}

}  // namespace player::deform
