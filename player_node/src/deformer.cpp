// SPDX-License-Identifier: MIT
// Deformer: FAP influence regions (geodesic raised-cosine, inverse-distance blended), jaw, lid,
// eyeball and head rotations, morph targets.
#include "player/deformer.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <stdexcept>

#include "fap/error.hpp"
#include "fap/fap_table.hpp"
#include "player/expression_tables.hpp"

namespace player {
namespace {

using Vec3 = Eigen::Vector3d;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kPi = std::numbers::pi;

double smoothstep(double e0, double e1, double x) {
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3 - 2 * t);
}
double raised_cosine(double d, double dmax) {
    return d >= dmax ? 0.0 : 0.5 * (1.0 + std::cos(kPi * d / dmax));
}

using PartMask = std::uint32_t;
constexpr PartMask bit(Part p) { return PartMask{1} << static_cast<unsigned>(p); }
constexpr PartMask kLipArea = bit(Part::Skin) | bit(Part::Lips) | bit(Part::MouthInside);

/// Vertex adjacency with edge lengths (CSR).
struct Graph {
    std::vector<std::uint32_t> offset, next;
    std::vector<float> length;
};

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

/// Multi-source geodesic (edge-path) distances up to `dmax` over vertices whose part is in
/// `allowed` (sources always count). Unreached vertices stay at infinity.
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

Vec3 vertex(const std::vector<float>& pos, std::size_t v) {
    return {pos[v * 3], pos[v * 3 + 1], pos[v * 3 + 2]};
}

/// How a translational FAP's region is formed: reach (metres) and the parts it may move.
struct RegionSpec {
    double reach = 0;
    PartMask parts = 0;
};

RegionSpec region_spec(int fap, const fap::Fapu& u) {
    if ((fap >= 4 && fap <= 13) || (fap >= 51 && fap <= 60) || fap == 16 || fap == 17) {
        return {0.32 * u.mw0, kLipArea};
    }
    if (fap == 18) {
        return {0.8 * u.mns0, bit(Part::Skin) | bit(Part::Lips)};
    }
    if (fap >= 31 && fap <= 38) {
        return {0.35 * u.es0, bit(Part::Skin) | bit(Part::Brow)};
    }
    if (fap >= 39 && fap <= 42) {
        return {0.4 * u.es0, bit(Part::Skin) | bit(Part::Lips)};
    }
    if (fap >= 43 && fap <= 45) {
        return {0.5 * u.mw0, bit(Part::Tongue)};
    }
    if (fap == 46) {
        return {0.8 * u.mw0, bit(Part::Tongue)};
    }
    if (fap == 61 || fap == 62) {
        return {0.22 * u.ens0, bit(Part::Skin)};
    }
    if (fap == 63 || fap == 64) {
        return {0.35 * u.ens0, bit(Part::Skin)};
    }
    if (fap >= 65 && fap <= 68) {
        return {0.5 * u.ens0, bit(Part::Skin) | bit(Part::Hair)};
    }
    return {};
}

int dominant_axis(const fap::Vec3& d) {
    const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
    return ax >= ay && ax >= az ? 0 : (ay >= az ? 1 : 2);
}

/// Least-squares sphere centre through `pts`; nullopt when too few or degenerate.
std::optional<Vec3> fit_sphere(const std::vector<Vec3>& pts) {
    if (pts.size() < 10) {
        return std::nullopt;
    }
    Eigen::MatrixXd a(static_cast<Eigen::Index>(pts.size()), 4);
    Eigen::VectorXd b(static_cast<Eigen::Index>(pts.size()));
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const auto r = static_cast<Eigen::Index>(i);
        a.row(r) << 2 * pts[i].x(), 2 * pts[i].y(), 2 * pts[i].z(), 1.0;
        b(r) = pts[i].squaredNorm();
    }
    const Eigen::Vector4d s = a.colPivHouseholderQr().solve(b);
    if (!s.allFinite()) {
        return std::nullopt;
    }
    return Vec3(s(0), s(1), s(2));
}

void rotate_about(std::span<float> out, std::uint32_t v, const Eigen::Matrix3d& r, const Vec3& c) {
    const std::size_t k = v * 3u;
    const Vec3 p(out[k], out[k + 1], out[k + 2]);
    const Vec3 q = c + r * (p - c);
    out[k] = static_cast<float>(q.x());
    out[k + 1] = static_cast<float>(q.y());
    out[k + 2] = static_cast<float>(q.z());
}

Eigen::Matrix3d rot_x(double a) { return Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix(); }

/// Elevation of p about an x-parallel axis through c (positive up, 0 straight ahead).
double elevation(const Vec3& p, const Vec3& c) { return std::atan2(p.y() - c.y(), p.z() - c.z()); }

std::array<double, 3> arr(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
Vec3 vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

/// "fap:open_jaw", "fap:3", optionally "@512": the FAP and the value the full target stands for.
std::pair<int, double> parse_morph_name(const std::string& name) {
    if (name.rfind("fap:", 0) != 0) {
        return {0, 0.0};
    }
    std::string body = name.substr(4);
    double unit = 1024.0;
    if (const auto at = body.find('@'); at != std::string::npos) {
        const std::string num = body.substr(at + 1);
        double v = 0;
        const auto res = std::from_chars(num.data(), num.data() + num.size(), v);
        if (res.ec == std::errc() && v != 0) {
            unit = v;
        }
        body = body.substr(0, at);
    }
    int n = 0;
    const auto res = std::from_chars(body.data(), body.data() + body.size(), n);
    if (res.ec != std::errc() || res.ptr != body.data() + body.size()) {
        n = fap::fap_number(body).value_or(0);
    }
    return {n >= 3 && n <= fap::kNumFaps ? n : 0, unit};
}

}  // namespace

Deformer::Deformer(const FaceMesh& mesh) : neutral_(mesh.positions), indices_(mesh.indices) {
    const std::size_t nv = mesh.vertex_count();
    FAP_REQUIRE(mesh.positions.size() == nv * 3 && mesh.parts.size() == nv,
                "FaceMesh needs 3 floats and 1 part per vertex (positions "
                        << mesh.positions.size() << ", parts " << mesh.parts.size() << ")");
    FAP_REQUIRE(mesh.indices.size() % 3 == 0, "indices must be triangles");
    for (const auto i : mesh.indices) {
        FAP_REQUIRE(i < nv, "index " << i << " out of range (" << nv << " vertices)");
    }
    fapu_ = fap::Fapu::from_neutral(mesh.feature_points());
    feature_vertex_ = mesh.feature_vertex;
    for (auto& f : feature_vertex_) {
        if (f >= static_cast<std::int32_t>(nv)) {
            f = -1;
        }
    }
    const auto fpv = [&](const char* id) {
        return mesh.vertex_of(fap::fp(id)) < static_cast<std::int32_t>(nv)
                       ? mesh.vertex_of(fap::fp(id))
                       : -1;
    };
    const auto fpos = [&](const char* id) {
        return vertex(neutral_, static_cast<std::size_t>(fpv(id)));
    };
    const Graph graph = build_graph(neutral_, indices_);
    const auto& parts = mesh.parts;

    for (int n = 1; n <= fap::kNumFaps; ++n) {
        const auto d = fap::fap_info(n).direction;
        direction_[static_cast<std::size_t>(n)] = {static_cast<float>(d.x), static_cast<float>(d.y),
                                                   static_cast<float>(d.z)};
    }

    // --- Translational regions, blended per axis by inverse distance so each feature point
    // moves by exactly its own FAP and the skin between points interpolates. ---
    struct Raw {
        int fap;
        int axis;
        double reach;
        std::vector<float> dist;
    };
    std::vector<Raw> raws;
    for (int n = 4; n <= 68; ++n) {
        const RegionSpec spec = region_spec(n, fapu_);
        const auto& info = fap::fap_info(n);
        if (spec.reach <= 0 || info.motion != fap::FapMotion::Translation) {
            continue;
        }
        const auto id = fap::parse_feature_point(info.feature_point);
        const int v = id ? mesh.vertex_of(*id) : -1;
        if (v < 0 || v >= static_cast<int>(nv)) {
            continue;  // the mesh has no such point: this FAP does nothing
        }
        raws.push_back(
                {n, dominant_axis(info.direction), spec.reach,
                 geodesic(graph, parts, {static_cast<std::uint32_t>(v)}, spec.reach, spec.parts)});
    }
    for (int axis = 0; axis < 3; ++axis) {
        for (std::size_t v = 0; v < nv; ++v) {
            double envelope = 0.0, inv_sum = 0.0;
            // Points sharing one feature point (e.g. 2.4 for FAPs 6 and 12) sit on different
            // axes, so within an axis each raw region belongs to a distinct point.
            for (const auto& r : raws) {
                if (r.axis != axis || !(r.dist[v] < kInf)) {
                    continue;
                }
                envelope = std::max(envelope, raised_cosine(r.dist[v], r.reach));
                const double d = r.dist[v] + 1e-6;
                inv_sum += 1.0 / (d * d);
            }
            if (envelope <= 0.0) {
                continue;
            }
            for (const auto& r : raws) {
                if (r.axis != axis || !(r.dist[v] < kInf)) {
                    continue;
                }
                const double d = r.dist[v] + 1e-6;
                const double w = envelope * (1.0 / (d * d)) / inv_sum;
                if (w > 1e-4) {
                    regions_[static_cast<std::size_t>(r.fap)].push_back(
                            {static_cast<std::uint32_t>(v), static_cast<float>(w)});
                }
            }
        }
    }

    // --- Eyes: sphere fit to each eyeball's vertices. ---
    for (int e = 0; e < 2; ++e) {
        const bool left = e == 0;
        Eye& eye = eyes_[static_cast<std::size_t>(e)];
        std::vector<Vec3> pts;
        for (std::size_t v = 0; v < nv; ++v) {
            const Part p = parts[v];
            const bool mine =
                    left ? (p == Part::LeftEyeWhite || p == Part::LeftIris || p == Part::LeftPupil)
                         : (p == Part::RightEyeWhite || p == Part::RightIris ||
                            p == Part::RightPupil);
            if (mine) {
                eye.vertices.push_back(static_cast<std::uint32_t>(v));
                pts.push_back(vertex(neutral_, v));
            }
        }
        const Vec3 pupil = fpos(left ? "3.5" : "3.6");
        const Vec3 centre = fit_sphere(pts).value_or(pupil - Vec3(0, 0, 1.15 * fapu_.irisd0));
        eye.centre = arr(centre);
        const double radius = (pupil - centre).norm();
        eye.pupil_edge =
                std::asin(std::clamp(fapu_.irisd0 / 6.0 / std::max(radius, 1e-9), 0.0, 1.0));
        eye.iris_edge =
                std::asin(std::clamp(fapu_.irisd0 / 2.0 / std::max(radius, 1e-9), 0.0, 1.0));
        for (const auto v : eye.vertices) {
            const Part p = parts[v];
            if (p == Part::LeftPupil || p == Part::RightPupil || p == Part::LeftIris ||
                p == Part::RightIris) {
                const Vec3 d = (vertex(neutral_, v) - centre).normalized();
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
        const int thrust = left ? 27 : 28;
        for (const auto v : eye.vertices) {
            regions_[static_cast<std::size_t>(thrust)].push_back({v, 1.0f});
        }
    }

    // --- Eyelids: rotation about the eye's x axis; per-vertex closing angle from the margin. ---
    // Boundary vertices (on an edge of one triangle): the lid margins of an eye opening.
    std::vector<std::uint8_t> boundary(nv, 0);
    {
        std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
        for (std::size_t t = 0; t + 2 < indices_.size(); t += 3) {
            for (int k = 0; k < 3; ++k) {
                auto a = indices_[t + static_cast<std::size_t>(k)],
                     b = indices_[t + static_cast<std::size_t>((k + 1) % 3)];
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
    }
    const std::array<const char*, 4> lid_fp{"3.1", "3.2", "3.3", "3.4"};
    const std::array<Part, 4> lid_part{Part::UpperLeftLid, Part::UpperRightLid, Part::LowerLeftLid,
                                       Part::LowerRightLid};
    std::array<std::vector<std::pair<double, double>>, 4> margin;  // (x, elevation) per lid
    std::array<std::vector<std::uint32_t>, 4> members;
    for (std::size_t l = 0; l < 4; ++l) {
        Lid& lid = lids_[l];
        lid.fap = 19 + static_cast<int>(l);  // 19 t_l, 20 t_r, 21 b_l, 22 b_r
        lid.sign = l < 2 ? 1.0 : -1.0;
        lid.feature_vertex = fpv(lid_fp[l]);
        lid.opposite_vertex = fpv(lid_fp[(l + 2) % 4]);
        const Vec3 c = vec(eyes_[l % 2].centre);
        lid.centre = arr(c);
        const bool has_part = std::find(parts.begin(), parts.end(), lid_part[l]) != parts.end();
        if (has_part) {
            for (std::size_t v = 0; v < nv; ++v) {
                if (parts[v] == lid_part[l]) {
                    members[l].push_back(static_cast<std::uint32_t>(v));
                }
            }
        } else if (lid.feature_vertex >= 0) {
            const auto d = geodesic(graph, parts, {static_cast<std::uint32_t>(lid.feature_vertex)},
                                    0.9 * fapu_.irisd0, bit(Part::Skin));
            const double y0 = c.y();
            for (std::size_t v = 0; v < nv; ++v) {
                if (d[v] < kInf && (vertex(neutral_, v).y() - y0) * lid.sign > 0) {
                    members[l].push_back(static_cast<std::uint32_t>(v));
                }
            }
        }
        for (const auto v : members[l]) {
            if (boundary[v]) {
                const Vec3 p = vertex(neutral_, v);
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
        const Vec3 c = vec(lid.centre);
        const double fp_full =
                elevation(vertex(neutral_, static_cast<std::size_t>(lid.feature_vertex)), c) -
                elevation(vertex(neutral_, static_cast<std::size_t>(lid.opposite_vertex)), c);
        const auto& other = margin[(l + 2) % 4];
        auto other_elevation = [&](double x) {  // the facing margin's elevation at x
            if (other.size() < 2) {
                return std::numeric_limits<double>::quiet_NaN();
            }
            if (x <= other.front().first) {
                return other.front().second;
            }
            if (x >= other.back().first) {
                return other.back().second;
            }
            const auto it = std::lower_bound(other.begin(), other.end(), std::pair{x, -1e9});
            const auto& b = *it;
            const auto& a = *(it - 1);
            const double t = (x - a.first) / std::max(b.first - a.first, 1e-12);
            return a.second + t * (b.second - a.second);
        };
        std::vector<std::uint32_t> margin_v;
        for (const auto v : members[l]) {
            if (boundary[v]) {
                margin_v.push_back(v);
            }
        }
        if (margin_v.empty()) {
            margin_v.push_back(static_cast<std::uint32_t>(lid.feature_vertex));
        }
        PartMask mask = 0;
        for (const auto v : members[l]) {
            mask |= bit(parts[v]);
        }
        const auto dist = geodesic(graph, parts, margin_v, 2.0 * fapu_.irisd0, mask);
        double dmax = 0;
        for (const auto v : members[l]) {
            if (dist[v] < kInf) {
                dmax = std::max(dmax, double(dist[v]));
            }
        }
        dmax = std::max(dmax * 1.15, 1e-6);
        for (const auto v : members[l]) {
            const Vec3 p = vertex(neutral_, v);
            // Closing angle of the margin at this x (the facing margin's elevation there).
            double full = fp_full;
            const double oe = other_elevation(p.x());
            double nearest = 1e9;
            std::uint32_t mv = margin_v.front();
            for (const auto m : margin_v) {
                const double dx = std::abs(vertex(neutral_, m).x() - p.x());
                if (dx < nearest) {
                    nearest = dx;
                    mv = m;
                }
            }
            if (!std::isnan(oe)) {
                full = elevation(vertex(neutral_, mv), c) -
                       other_elevation(vertex(neutral_, mv).x());
            }
            if (full * lid.sign < 0) {
                full = 0;
            }
            const double w = dist[v] < kInf ? raised_cosine(dist[v], dmax) : 0.0;
            if (w * std::abs(full) > 1e-6) {
                lid.vertices.push_back({v, static_cast<float>(full * w)});
            }
        }
    }

    // --- Jaw: rotation about the temporomandibular axis, weights split at the lips. ---
    chin_vertex_ = fpv("2.1");
    {
        const double s = fapu_.es0 / 0.063;
        Vec3 j = Vec3::Zero();
        int nj = 0;
        for (const char* id : {"10.7", "10.8", "10.9", "10.10"}) {
            if (fpv(id) >= 0) {
                j += fpos(id);
                ++nj;
            }
        }
        if (nj > 0) {
            j = j / nj + Vec3(0, -0.004 * s, 0.010 * s);
        } else {
            const Vec3 eye = 0.5 * (fpos("3.5") + fpos("3.6"));
            j = Vec3(0, eye.y() - 0.6 * fapu_.ens0, eye.z() - 1.3 * fapu_.es0);
        }
        j.x() = 0;
        jaw_axis_ = arr(j);
        const Vec3 corners = 0.5 * (fpos("8.3") + fpos("8.4"));
        const Vec3 mouth = 0.5 * (fpos("2.2") + (fpv("2.3") >= 0 ? fpos("2.3") : fpos("2.2")));
        const double y_chin = chin_vertex_ >= 0 ? fpos("2.1").y() : mouth.y() - 2.2 * fapu_.mns0;
        std::vector<std::uint32_t> up_seeds, lo_seeds;
        for (const char* id : {"2.2", "2.6", "2.7", "8.1", "8.5", "8.6", "9.15"}) {
            if (fpv(id) >= 0)
                up_seeds.push_back(static_cast<std::uint32_t>(fpv(id)));
        }
        for (const char* id : {"2.3", "2.8", "2.9", "8.2", "8.7", "8.8", "2.10", "2.1"}) {
            if (fpv(id) >= 0)
                lo_seeds.push_back(static_cast<std::uint32_t>(fpv(id)));
        }
        const double reach = 3.0 * fapu_.mw0;
        const auto du = geodesic(graph, parts, up_seeds, reach, kLipArea);
        const auto dl = lo_seeds.empty() ? std::vector<float>(nv, kInf)
                                         : geodesic(graph, parts, lo_seeds, reach, kLipArea);
        // The jaw line in the side view: from the lip corners back up to the joint.
        const Eigen::Vector2d a(corners.z(), corners.y()), b(j.z(), j.y());
        const Eigen::Vector2d dir = (b - a).normalized();
        const double below_sign = [&] {
            const Eigen::Vector2d q(chin_vertex_ >= 0 ? fpos("2.1").z() : corners.z(), y_chin);
            const double cr = dir.x() * (q - a).y() - dir.y() * (q - a).x();
            return cr < 0 ? -1.0 : 1.0;
        }();
        for (std::size_t v = 0; v < nv; ++v) {
            const Part p = parts[v];
            double w = 0;
            if (p == Part::LowerTeeth || p == Part::Tongue) {
                w = 1;
            } else if (p == Part::Skin || p == Part::Lips || p == Part::MouthInside) {
                const Vec3 q = vertex(neutral_, v);
                const Eigen::Vector2d q2(q.z(), q.y());
                const double side = below_sign * (dir.x() * (q2 - a).y() - dir.y() * (q2 - a).x());
                double wg = smoothstep(-0.15 * fapu_.mw0, 0.2 * fapu_.mw0, side);
                wg *= smoothstep(j.z() - 0.5 * fapu_.mw0, j.z(), q.z());
                wg *= smoothstep(y_chin - 2.2 * fapu_.mns0, y_chin - 0.6 * fapu_.mns0, q.y());
                const double dsum = double(du[v]) + double(dl[v]);
                double wl = wg;
                if (du[v] < kInf && dl[v] < kInf) {
                    wl = smoothstep(0.35, 0.65, du[v] / dsum);
                } else if (dl[v] < kInf) {
                    wl = 1;
                } else if (du[v] < kInf) {
                    wl = 0;
                }
                const double m =
                        1.0 - smoothstep(0.6 * fapu_.mw0, 0.95 * fapu_.mw0, (q - mouth).norm());
                w = wg + (wl - wg) * m;
                if (p == Part::MouthInside) {
                    w = wl;
                }
            }
            if (static_cast<int>(v) == chin_vertex_) {
                w = 1;  // the jaw FAP is defined by 2.1
            }
            if (w > 1e-4) {
                jaw_.push_back({static_cast<std::uint32_t>(v), static_cast<float>(w)});
            }
        }
        for (const int n : {5, 10, 11, 52, 57, 58}) {
            const auto id = fap::parse_feature_point(fap::fap_info(n).feature_point);
            const int fv = id ? mesh.vertex_of(*id) : -1;
            for (const auto& [v, w] : jaw_) {
                if (static_cast<int>(v) == fv) {
                    lip_jaw_weight_[static_cast<std::size_t>(n)] = w;
                }
            }
        }
        regions_[14] = jaw_;
        regions_[15] = jaw_;
    }

    // --- Head: rotation about 7.1, blended down the neck. ---
    {
        Vec3 pivot;
        if (fpv("7.1") >= 0) {
            pivot = fpos("7.1");
        } else {
            const Vec3 eye = 0.5 * (fpos("3.5") + fpos("3.6"));
            pivot = Vec3(0, eye.y() - 1.5 * fapu_.ens0, eye.z() - 1.6 * fapu_.es0);
        }
        head_pivot_ = arr(pivot);
        for (std::size_t v = 0; v < nv; ++v) {
            const Part p = parts[v];
            double w = 1;
            if (p == Part::Skin || p == Part::Hair) {
                w = smoothstep(pivot.y() - 1.4 * fapu_.ens0, pivot.y() - 0.1 * fapu_.ens0,
                               vertex(neutral_, v).y());
            }
            if (w >= 1.0) {
                head_full_.push_back(static_cast<std::uint32_t>(v));
            } else if (w > 1e-4) {
                head_partial_.push_back({static_cast<std::uint32_t>(v), static_cast<float>(w)});
            }
        }
    }

    // --- Tongue roll: lateral offsets from the tongue's midline. ---
    if (fpv("6.1") >= 0) {
        const double x0 = fpos("6.1").x();
        for (std::size_t v = 0; v < nv; ++v) {
            if (parts[v] == Part::Tongue) {
                tongue_roll_.push_back({static_cast<std::uint32_t>(v),
                                        static_cast<float>(vertex(neutral_, v).x() - x0)});
            }
        }
    }

    // --- Morph targets. ---
    for (const auto& mt : mesh.morph_targets) {
        FAP_REQUIRE(mt.deltas.size() == neutral_.size(),
                    "morph target '" << mt.name << "' has " << mt.deltas.size()
                                     << " floats, expected " << neutral_.size());
        const auto [n, unit] = parse_morph_name(mt.name);
        morph_deltas_.push_back(mt.deltas);
        morph_fap_.push_back(n);
        morph_unit_value_.push_back(unit);
        morph_weight_.push_back(0.0f);
    }
}

void Deformer::set_morph_weight(std::size_t target, float weight) {
    morph_weight_.at(target) = weight;
}

std::size_t Deformer::region_size(int fap) const {
    return fap >= 1 && fap <= fap::kNumFaps ? regions_[static_cast<std::size_t>(fap)].size() : 0;
}

FapValues Deformer::resolve_faps(const fap::FapFrame& frame) {
    FapValues v{};
    add_high_level_faps(frame, v);
    for (int n = 3; n <= fap::kNumFaps; ++n) {
        if (frame.has(n)) {
            v[static_cast<std::size_t>(n)] = frame.value(n);
        }
    }
    return v;
}

void Deformer::apply(const fap::FapFrame& frame, std::span<float> out_positions,
                     std::span<float> out_normals) const {
    apply_values(resolve_faps(frame), out_positions, out_normals);
}

void Deformer::apply_translation(int fap, double amount, std::span<float> out) const {
    const auto& dir = direction_[static_cast<std::size_t>(fap)];
    const auto dx = static_cast<float>(dir[0] * amount), dy = static_cast<float>(dir[1] * amount),
               dz = static_cast<float>(dir[2] * amount);
    for (const auto& [v, w] : regions_[static_cast<std::size_t>(fap)]) {
        out[v * 3u] += dx * w;
        out[v * 3u + 1] += dy * w;
        out[v * 3u + 2] += dz * w;
    }
}

void Deformer::apply_values(const FapValues& values, std::span<float> out,
                            std::span<float> out_normals) const {
    FAP_REQUIRE(out.size() == neutral_.size(),
                "out_positions has " << out.size() << " floats, expected " << neutral_.size());
    FAP_REQUIRE(
            out_normals.empty() || out_normals.size() == neutral_.size(),
            "out_normals has " << out_normals.size() << " floats, expected " << neutral_.size());
    std::copy(neutral_.begin(), neutral_.end(), out.begin());
    auto val = [&](int n) {
        const double v = values[static_cast<std::size_t>(n)];
        return std::isfinite(v) ? v : 0.0;
    };
    std::array<bool, fap::kNumFaps + 1> by_morph{};
    for (std::size_t t = 0; t < morph_deltas_.size(); ++t) {
        const int n = morph_fap_[t];
        const double w = n > 0 ? val(n) / morph_unit_value_[t] : morph_weight_[t];
        if (n > 0) {
            by_morph[static_cast<std::size_t>(n)] = true;
        }
        if (w == 0.0) {
            continue;
        }
        const auto wf = static_cast<float>(w);
        const auto& d = morph_deltas_[t];
        for (std::size_t i = 0; i < out.size(); ++i) {
            out[i] += wf * d[i];
        }
    }
    auto active = [&](int n) { return val(n) != 0.0 && !by_morph[static_cast<std::size_t>(n)]; };

    // Jaw angle that lowers 2.1 by open_jaw x MNS.
    double jaw_angle = 0.0;
    const Vec3 jaw_axis = vec(jaw_axis_);
    if (active(3) && chin_vertex_ >= 0) {
        const Vec3 chin = vertex(neutral_, static_cast<std::size_t>(chin_vertex_)) - jaw_axis;
        const double rho = std::hypot(chin.y(), chin.z());
        const double drop = val(3) * fapu_.mns0 / 1024.0;
        const double target = std::asin(std::clamp((chin.y() - drop) / rho, -1.0, 1.0));
        jaw_angle = std::clamp(std::atan2(chin.y(), chin.z()) - target, -0.6, 0.9);
    }

    // Translations (FAPU-scaled), including jaw thrust/shift and eyeball thrust. Lower-lip FAPs
    // are absolute displacements of their point: a lowering value already contains the drop the
    // jaw gives that point (up to the value), so that part is not applied twice.
    for (int n = 4; n <= fap::kNumFaps; ++n) {
        if (!active(n) || regions_[static_cast<std::size_t>(n)].empty()) {
            continue;
        }
        const auto unit = fap::fap_info(n).unit;
        if (unit == fap::FapuKind::AU || unit == fap::FapuKind::None) {
            continue;
        }
        double amount = val(n) * fapu_.distance(unit) / 1024.0;
        const float lw = lip_jaw_weight_[static_cast<std::size_t>(n)];
        if (lw > 0 && jaw_angle != 0.0 && amount < 0) {
            const auto id = fap::parse_feature_point(fap::fap_info(n).feature_point);
            const int fv =
                    id ? feature_vertex_[static_cast<std::size_t>(*fap::feature_point_index(*id))]
                       : -1;
            if (fv >= 0) {
                const Vec3 p = vertex(neutral_, static_cast<std::size_t>(fv));
                const double jaw_drop =
                        p.y() - (jaw_axis + rot_x(jaw_angle * lw) * (p - jaw_axis)).y();
                amount += std::clamp(jaw_drop, 0.0, -amount);
            }
        }
        apply_translation(n, amount, out);
    }

    if (jaw_angle != 0.0) {
        for (const auto& [v, w] : jaw_) {
            rotate_about(out, v, rot_x(jaw_angle * w), jaw_axis);
        }
    }

    // Eyelids: rotate about the eyeball's x axis; the feature point's height is exact.
    for (const Lid& lid : lids_) {
        if (!active(lid.fap) || lid.vertices.empty()) {
            continue;
        }
        const Vec3 c = vec(lid.centre);
        const Vec3 p = vertex(neutral_, static_cast<std::size_t>(lid.feature_vertex));
        const double rho = std::hypot(p.y() - c.y(), p.z() - c.z());
        const double y_target = p.y() - lid.sign * val(lid.fap) * fapu_.irisd0 / 1024.0;
        const double target = std::asin(std::clamp((y_target - c.y()) / rho, -1.0, 1.0));
        const double needed = elevation(p, c) - target;
        const double full =
                elevation(p, c) -
                elevation(vertex(neutral_, static_cast<std::size_t>(lid.opposite_vertex)), c);
        const double f = std::abs(full) > 1e-9 ? std::clamp(needed / full, -1.5, 1.0) : 0.0;
        for (const auto& lv : lid.vertices) {
            rotate_about(out, lv.vertex, rot_x(f * lv.full_angle), c);
        }
    }

    // Pupils, then eyeball rotation about the (possibly thrust) centre.
    for (std::size_t e = 0; e < 2; ++e) {
        const Eye& eye = eyes_[e];
        if (eye.vertices.empty()) {
            continue;
        }
        Vec3 c = vec(eye.centre);
        const int thrust = e == 0 ? 27 : 28;
        if (active(thrust)) {
            c.z() += val(thrust) * fapu_.es0 / 1024.0;
        }
        const int dil = e == 0 ? 29 : 30;
        if (active(dil) && !eye.pupil.empty()) {
            const double radius = std::sin(eye.pupil_edge);
            const double rp = std::clamp(
                    radius + 0.5 * val(dil) * fapu_.irisd0 / 1024.0 /
                                     std::max(1e-9, (vertex(neutral_, eye.pupil.front()) -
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
        if (active(yaw) || active(pitch)) {
            const auto& dy = fap::fap_info(yaw).direction;
            const auto& dp = fap::fap_info(pitch).direction;
            const Eigen::Matrix3d r = (Eigen::AngleAxisd(val(yaw) * 1e-5, Vec3(dy.x, dy.y, dy.z)) *
                                       Eigen::AngleAxisd(val(pitch) * 1e-5, Vec3(dp.x, dp.y, dp.z)))
                                              .toRotationMatrix();
            for (const auto v : eye.vertices) {
                rotate_about(out, v, r, c);
            }
        }
    }

    // Tongue roll: both sides turn up about the midline.
    if (active(47) && !tongue_roll_.empty()) {
        const double angle = std::clamp(val(47) * 1e-5, -0.5, 1.2);
        const double ca = std::cos(angle), sa = std::sin(angle);
        for (const auto& [v, dx] : tongue_roll_) {
            out[v * 3u] += static_cast<float>(dx * (ca - 1.0));
            out[v * 3u + 1] += static_cast<float>(std::abs(dx) * sa);
        }
    }

    // Head: yaw * pitch * roll about 7.1; the neck blends by slerp from identity.
    if (active(48) || active(49) || active(50)) {
        const auto& ap = fap::fap_info(48).direction;
        const auto& ay = fap::fap_info(49).direction;
        const auto& ar = fap::fap_info(50).direction;
        const Eigen::Quaterniond q = Eigen::AngleAxisd(val(49) * 1e-5, Vec3(ay.x, ay.y, ay.z)) *
                                     Eigen::AngleAxisd(val(48) * 1e-5, Vec3(ap.x, ap.y, ap.z)) *
                                     Eigen::AngleAxisd(val(50) * 1e-5, Vec3(ar.x, ar.y, ar.z));
        const Vec3 pivot = vec(head_pivot_);
        const Eigen::Matrix3d full = q.toRotationMatrix();
        for (const auto v : head_full_) {
            rotate_about(out, v, full, pivot);
        }
        const Eigen::Quaterniond id = Eigen::Quaterniond::Identity();
        for (const auto& [v, w] : head_partial_) {
            rotate_about(out, v, id.slerp(w, q).toRotationMatrix(), pivot);
        }
    }

    if (!out_normals.empty()) {
        compute_normals(out, indices_, out_normals);
    }
}

fap::FeaturePointSet Deformer::deformed_feature_points(const fap::FapFrame& frame) const {
    std::vector<float> pos(neutral_.size()), nrm;
    apply(frame, pos, nrm);
    fap::FeaturePointSet set;
    const auto infos = fap::feature_points();
    for (std::size_t i = 0; i < infos.size(); ++i) {
        const auto v = feature_vertex_[i];
        if (v >= 0) {
            const auto k = static_cast<std::size_t>(v) * 3;
            set.set(infos[i].id, {pos[k], pos[k + 1], pos[k + 2]});
        }
    }
    return set;
}

}  // namespace player
