// SPDX-License-Identifier: MIT
// The 84 MPEG-4 FDP feature points and FeaturePointSet (mpeg4-fba.md §6).
#include "fap/feature_points.hpp"

#include <charconv>
#include <stdexcept>

#include "fap/error.hpp"

namespace fap {
namespace {

// clang-format off
constexpr std::array<FeaturePointInfo, kNumFeaturePoints> kPoints{{
    {{2, 1}, "bottom of the chin"},
    {{2, 2}, "middle point of the inner upper lip contour"},
    {{2, 3}, "middle point of the inner lower lip contour"},
    {{2, 4}, "left corner of the inner lip contour"},
    {{2, 5}, "right corner of the inner lip contour"},
    {{2, 6}, "midpoint between 2.2 and 2.4 on the inner upper lip"},
    {{2, 7}, "midpoint between 2.2 and 2.5 on the inner upper lip"},
    {{2, 8}, "midpoint between 2.3 and 2.4 on the inner lower lip"},
    {{2, 9}, "midpoint between 2.3 and 2.5 on the inner lower lip"},
    {{2, 10}, "chin boss"},
    {{2, 11}, "left corner of the chin"},
    {{2, 12}, "right corner of the chin"},
    {{2, 13}, "left corner of the jaw bone"},
    {{2, 14}, "right corner of the jaw bone"},
    {{3, 1}, "centre of the upper inner left eyelid"},
    {{3, 2}, "centre of the upper inner right eyelid"},
    {{3, 3}, "centre of the lower inner left eyelid"},
    {{3, 4}, "centre of the lower inner right eyelid"},
    {{3, 5}, "centre of the left pupil"},
    {{3, 6}, "centre of the right pupil"},
    {{3, 7}, "outer corner of the left eye"},
    {{3, 8}, "inner corner of the right eye"},
    {{3, 9}, "centre of the lower outer left eyelid"},
    {{3, 10}, "centre of the lower outer right eyelid"},
    {{3, 11}, "inner corner of the left eye"},
    {{3, 12}, "outer corner of the right eye"},
    {{3, 13}, "centre of the upper outer left eyelid"},
    {{3, 14}, "centre of the upper outer right eyelid"},
    {{4, 1}, "inner end of the left eyebrow"},
    {{4, 2}, "inner end of the right eyebrow"},
    {{4, 3}, "uppermost point of the left eyebrow"},
    {{4, 4}, "uppermost point of the right eyebrow"},
    {{4, 5}, "outer end of the left eyebrow"},
    {{4, 6}, "outer end of the right eyebrow"},
    {{5, 1}, "centre of the left cheek"},
    {{5, 2}, "centre of the right cheek"},
    {{5, 3}, "left cheek bone"},
    {{5, 4}, "right cheek bone"},
    {{6, 1}, "tip of the tongue"},
    {{6, 2}, "centre of the tongue body"},
    {{6, 3}, "left border of the tongue"},
    {{6, 4}, "right border of the tongue"},
    {{7, 1}, "top of the spine, centre of head rotation"},
    {{8, 1}, "middle point of the outer upper lip contour"},
    {{8, 2}, "middle point of the outer lower lip contour"},
    {{8, 3}, "left corner of the outer lip contour"},
    {{8, 4}, "right corner of the outer lip contour"},
    {{8, 5}, "midpoint between 8.3 and 8.1 on the outer upper lip"},
    {{8, 6}, "midpoint between 8.4 and 8.1 on the outer upper lip"},
    {{8, 7}, "midpoint between 8.3 and 8.2 on the outer lower lip"},
    {{8, 8}, "midpoint between 8.4 and 8.2 on the outer lower lip"},
    {{8, 9}, "right high point of the Cupid's bow"},
    {{8, 10}, "left high point of the Cupid's bow"},
    {{9, 1}, "left nostril border"},
    {{9, 2}, "right nostril border"},
    {{9, 3}, "nose tip"},
    {{9, 4}, "bottom right edge of the nose"},
    {{9, 5}, "bottom left edge of the nose"},
    {{9, 6}, "right upper edge of the nose bone"},
    {{9, 7}, "left upper edge of the nose bone"},
    {{9, 8}, "top of the upper teeth"},
    {{9, 9}, "bottom of the lower teeth"},
    {{9, 10}, "bottom of the upper teeth"},
    {{9, 11}, "top of the lower teeth"},
    {{9, 12}, "middle lower edge of the nose bone"},
    {{9, 13}, "left lower edge of the nose bone"},
    {{9, 14}, "right lower edge of the nose bone"},
    {{9, 15}, "bottom middle edge of the nose"},
    {{10, 1}, "top of the left ear"},
    {{10, 2}, "top of the right ear"},
    {{10, 3}, "back of the left ear"},
    {{10, 4}, "back of the right ear"},
    {{10, 5}, "bottom of the left ear lobe"},
    {{10, 6}, "bottom of the right ear lobe"},
    {{10, 7}, "lower contact point between the left lobe and the face"},
    {{10, 8}, "lower contact point between the right lobe and the face"},
    {{10, 9}, "upper contact point between the left ear and the face"},
    {{10, 10}, "upper contact point between the right ear and the face"},
    {{11, 1}, "middle border between hair and forehead"},
    {{11, 2}, "right border between hair and forehead"},
    {{11, 3}, "left border between hair and forehead"},
    {{11, 4}, "top of the skull"},
    {{11, 5}, "hair thickness over 11.4"},
    {{11, 6}, "back of the skull"},
}};
// clang-format on

// Points per group 2..11, and the dense index of each group's first point.
constexpr std::array<int, 10> kGroupSize{14, 14, 6, 4, 4, 1, 10, 15, 10, 6};

constexpr std::array<int, 11> group_offsets() {
    std::array<int, 11> off{};
    for (std::size_t g = 0; g < kGroupSize.size(); ++g) {
        off[g + 1] = off[g] + kGroupSize[g];
    }
    return off;
}
constexpr std::array<int, 11> kGroupOffset = group_offsets();
static_assert(kGroupOffset[10] == kNumFeaturePoints);

constexpr bool points_are_in_order() {
    for (std::size_t g = 0; g < kGroupSize.size(); ++g) {
        for (int i = 0; i < kGroupSize[g]; ++i) {
            const auto& p = kPoints[static_cast<std::size_t>(kGroupOffset[g] + i)];
            if (p.id.group != g + 2 || p.id.index != i + 1) {
                return false;
            }
        }
    }
    return true;
}
static_assert(points_are_in_order(), "kPoints must list 2.1..11.6 in canonical order");

}  // namespace

std::string FeaturePointId::str() const {
    return std::to_string(group) + "." + std::to_string(index);
}

std::span<const FeaturePointInfo, kNumFeaturePoints> feature_points() { return kPoints; }

std::optional<int> feature_point_index(FeaturePointId id) {
    if (id.group < 2 || id.group > 11) {
        return std::nullopt;
    }
    const auto g = static_cast<std::size_t>(id.group - 2);
    if (id.index < 1 || id.index > kGroupSize[g]) {
        return std::nullopt;
    }
    return kGroupOffset[g] + id.index - 1;
}

std::optional<FeaturePointId> parse_feature_point(std::string_view text) {
    const auto dot = text.find('.');
    if (dot == std::string_view::npos) {
        return std::nullopt;
    }
    int group = 0;
    int index = 0;
    const char* gb = text.data();
    const char* ge = text.data() + dot;
    const char* ib = ge + 1;
    const char* ie = text.data() + text.size();
    auto [gp, gec] = std::from_chars(gb, ge, group);
    auto [ip, iec] = std::from_chars(ib, ie, index);
    if (gec != std::errc{} || gp != ge || iec != std::errc{} || ip != ie || ib == ie) {
        return std::nullopt;
    }
    if (group < 0 || group > 255 || index < 0 || index > 255) {
        return std::nullopt;
    }
    const FeaturePointId id{static_cast<std::uint8_t>(group), static_cast<std::uint8_t>(index)};
    if (!feature_point_index(id)) {
        return std::nullopt;
    }
    return id;
}

FeaturePointId fp(std::string_view text) {
    if (auto id = parse_feature_point(text)) {
        return *id;
    }
    throw std::invalid_argument("not an MPEG-4 feature point id: '" + std::string(text) + "'");
}

namespace {
std::size_t checked_index(FeaturePointId id) {
    auto i = feature_point_index(id);
    FAP_REQUIRE(i.has_value(),
                "feature point " << id.str() << " is not one of the 84 MPEG-4 points");
    return static_cast<std::size_t>(*i);
}
}  // namespace

void FeaturePointSet::set(FeaturePointId id, Vec3 p) { points_[checked_index(id)] = p; }
void FeaturePointSet::clear(FeaturePointId id) { points_[checked_index(id)].reset(); }
bool FeaturePointSet::has(FeaturePointId id) const {
    return points_[checked_index(id)].has_value();
}
std::optional<Vec3> FeaturePointSet::get(FeaturePointId id) const {
    return points_[checked_index(id)];
}

Vec3 FeaturePointSet::at(FeaturePointId id) const {
    const auto& p = points_[checked_index(id)];
    if (!p) {
        throw InputError("feature point " + id.str() + " is required but not set");
    }
    return *p;
}

int FeaturePointSet::count() const {
    int n = 0;
    for (const auto& p : points_) {
        n += p.has_value() ? 1 : 0;
    }
    return n;
}

}  // namespace fap
