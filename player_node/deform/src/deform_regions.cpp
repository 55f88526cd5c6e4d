// SPDX-License-Identifier: MIT
// Translational FAP regions: geodesic raised cosines blended per axis by inverse distance.
#include "deform_regions.hpp"

#include <utility>

#include "deform_jaw.hpp"
#include "fap/fap_table.hpp"

namespace player::deform {
namespace {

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

// A brow FAP leaves the eye corners (canthi, tied to the skull) where they are: its weight is 0
// within the first share of ES0 of a corner and full beyond the second. A clone's corner pulled
// along with the brow read, to a tracker measuring the brow against it, as a brow that had not
// moved (or moved the other way).
constexpr double kCanthusHeld = 0.03;
constexpr double kCanthusFade = 0.15;

bool moves_a_brow(int fap) { return fap >= 31 && fap <= 38; }

int dominant_axis(const fap::Vec3& d) {
    const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
    return ax >= ay && ax >= az ? 0 : (ay >= az ? 1 : 2);
}

}  // namespace

TranslationRegions::TranslationRegions(const NeutralFace& face) {
    const std::size_t nv = face.vertex_count;
    for (int n = 1; n <= fap::kNumFaps; ++n) {
        const auto d = fap::fap_info(n).direction;
        direction_[static_cast<std::size_t>(n)] = {static_cast<float>(d.x), static_cast<float>(d.y),
                                                   static_cast<float>(d.z)};
    }
    struct Raw {
        int fap;
        int axis;
        double reach;
        std::vector<float> dist;
    };
    std::vector<Raw> raws;
    for (int n = 4; n <= 68; ++n) {
        const RegionSpec spec = region_spec(n, face.fapu);
        const auto& info = fap::fap_info(n);
        if (spec.reach <= 0 || info.motion != fap::FapMotion::Translation) {
            continue;
        }
        const auto id = fap::parse_feature_point(info.feature_point);
        const int v = id ? face.mesh.vertex_of(*id) : -1;
        if (v < 0 || v >= static_cast<int>(nv)) {
            continue;  // the mesh has no such point: this FAP does nothing
        }
        raws.push_back({n, dominant_axis(info.direction), spec.reach,
                        geodesic(face.graph, face.parts, {static_cast<std::uint32_t>(v)},
                                 spec.reach, spec.parts)});
    }
    const FadeNear canthus_hold(face, {"3.7", "3.8", "3.11", "3.12"}, kCanthusHeld * face.fapu.es0,
                                kCanthusFade * face.fapu.es0);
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
                double w = envelope * (1.0 / (d * d)) / inv_sum;
                if (moves_a_brow(r.fap)) {
                    w *= canthus_hold(face.position(v));
                }
                if (w > 1e-4) {
                    regions_[static_cast<std::size_t>(r.fap)].push_back(
                            {static_cast<std::uint32_t>(v), static_cast<float>(w)});
                }
            }
        }
    }
}

void TranslationRegions::set(int fap, std::vector<Influence> region) {
    regions_.at(static_cast<std::size_t>(fap)) = std::move(region);
}

std::size_t TranslationRegions::size(int fap) const {
    return fap >= 1 && fap <= fap::kNumFaps ? regions_[static_cast<std::size_t>(fap)].size() : 0;
}

void TranslationRegions::apply(const FapInput& in, const Jaw& jaw, double jaw_angle,
                               std::span<float> out) const {
    for (int n = 4; n <= fap::kNumFaps; ++n) {
        const auto& region = regions_[static_cast<std::size_t>(n)];
        if (!in.active(n) || region.empty()) {
            continue;
        }
        const auto unit = fap::fap_info(n).unit;
        if (unit == fap::FapuKind::AU || unit == fap::FapuKind::None) {
            continue;
        }
        const double amount = jaw.without_own_drop(n, in.value(n) * in.fapu.distance(unit) / 1024.0,
                                                   jaw_angle, in.neutral);
        const auto& dir = direction_[static_cast<std::size_t>(n)];
        const auto dx = static_cast<float>(dir[0] * amount),
                   dy = static_cast<float>(dir[1] * amount),
                   dz = static_cast<float>(dir[2] * amount);
        for (const auto& [v, w] : region) {
            out[v * 3u] += dx * w;
            out[v * 3u + 1] += dy * w;
            out[v * 3u + 2] += dz * w;
        }
    }
}

}  // namespace player::deform
