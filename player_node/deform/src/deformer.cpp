// SPDX-License-Identifier: MIT
// Deformer: builds one unit per mechanism from the neutral face and applies them in order
// (morphs, translations, jaw, lids, eyes, tongue, head), then recomputes the normals.
#include "player/deformer.hpp"

#include <algorithm>

#include "deform_eyes.hpp"
#include "deform_head.hpp"
#include "deform_jaw.hpp"
#include "deform_lids.hpp"
#include "deform_morphs.hpp"
#include "deform_regions.hpp"
#include "deform_tongue.hpp"
#include "fap/error.hpp"
#include "neutral_face.hpp"
#include "player/expression_tables.hpp"

namespace player {
namespace {

/// The mesh's feature point vertices, -1 where unmapped or out of range.
std::array<std::int32_t, fap::kNumFeaturePoints> mapped_feature_vertices(
        const deform::NeutralFace& face) {
    auto vertices = face.mesh.feature_vertex;
    for (auto& v : vertices) {
        if (v >= static_cast<std::int32_t>(face.vertex_count)) {
            v = -1;
        }
    }
    return vertices;
}

}  // namespace

struct Deformer::Mechanisms {
    explicit Mechanisms(const deform::NeutralFace& face)
        : neutral(face.positions),
          indices(face.mesh.indices),
          fapu(face.fapu),
          feature_vertex(mapped_feature_vertices(face)),
          regions(face),
          eyes(face),
          lids(face, eyes),
          jaw(face),
          head(face),
          tongue(face),
          morphs(face.mesh) {
        regions.set(14, jaw.influences());  // jaw thrust and shift move the jaw rigidly
        regions.set(15, jaw.influences());
        regions.set(27, eyes.thrust_region(0));
        regions.set(28, eyes.thrust_region(1));
    }

    std::vector<float> neutral;
    std::vector<std::uint32_t> indices;
    fap::Fapu fapu;
    std::array<std::int32_t, fap::kNumFeaturePoints> feature_vertex;
    deform::TranslationRegions regions;
    deform::Eyes eyes;
    deform::Lids lids;  // after eyes: a lid turns about its eyeball's centre
    deform::Jaw jaw;
    deform::Head head;
    deform::TongueRoll tongue;
    deform::Morphs morphs;
};

Deformer::Deformer(const FaceMesh& neutral)
    : mechanisms_(std::make_shared<const Mechanisms>(deform::NeutralFace(neutral))),
      morph_weight_(mechanisms_->morphs.size(), 0.0f) {}

void Deformer::set_morph_weight(std::size_t target, float weight) {
    morph_weight_.at(target) = weight;
}

int Deformer::morph_fap(std::size_t target) const { return mechanisms_->morphs.fap(target); }

const fap::Fapu& Deformer::fapu() const { return mechanisms_->fapu; }

std::size_t Deformer::vertex_count() const { return mechanisms_->neutral.size() / 3; }

std::size_t Deformer::region_size(int fap) const { return mechanisms_->regions.size(fap); }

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

void Deformer::apply_values(const FapValues& values, std::span<float> out,
                            std::span<float> out_normals) const {
    const Mechanisms& m = *mechanisms_;
    FAP_REQUIRE(out.size() == m.neutral.size(),
                "out_positions has " << out.size() << " floats, expected " << m.neutral.size());
    FAP_REQUIRE(
            out_normals.empty() || out_normals.size() == m.neutral.size(),
            "out_normals has " << out_normals.size() << " floats, expected " << m.neutral.size());
    std::copy(m.neutral.begin(), m.neutral.end(), out.begin());
    deform::FapInput in{m.neutral, m.fapu, values};
    m.morphs.apply(morph_weight_, in, out);
    // The jaw angle comes first: lower-lip translations take out the drop it gives them.
    const double jaw_angle = m.jaw.angle(in);
    m.regions.apply(in, m.jaw, jaw_angle, out);
    m.jaw.rotate(jaw_angle, out);
    m.lids.apply(in, out);
    m.eyes.apply(in, out);
    m.tongue.apply(in, out);
    m.head.apply(in, out);
    if (!out_normals.empty()) {
        compute_normals(out, m.indices, out_normals);
    }
}

fap::FeaturePointSet Deformer::deformed_feature_points(const fap::FapFrame& frame) const {
    std::vector<float> pos(mechanisms_->neutral.size()), nrm;
    apply(frame, pos, nrm);
    fap::FeaturePointSet set;
    const auto infos = fap::feature_points();
    for (std::size_t i = 0; i < infos.size(); ++i) {
        const auto v = mechanisms_->feature_vertex[i];
        if (v >= 0) {
            const auto k = static_cast<std::size_t>(v) * 3;
            set.set(infos[i].id, {pos[k], pos[k + 1], pos[k + 2]});
        }
    }
    return set;
}

}  // namespace player
