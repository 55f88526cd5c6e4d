// SPDX-License-Identifier: MIT
// The 84 MPEG-4 FDP feature points (2.1 ... 11.6) and a dense container of their positions.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "fap/fap_table.hpp"

namespace fap {

inline constexpr int kNumFeaturePoints = 84;

/// A feature point id "group.index", e.g. {3, 5} is 3.5, the left pupil.
struct FeaturePointId {
    std::uint8_t group = 0;
    std::uint8_t index = 0;
    friend constexpr bool operator==(const FeaturePointId&, const FeaturePointId&) = default;
    [[nodiscard]] std::string str() const;  ///< "3.5"
};

struct FeaturePointInfo {
    FeaturePointId id;
    std::string_view description;
};

/// All 84 points in canonical order (2.1 .. 2.14, 3.1 .. 3.14, ..., 11.1 .. 11.6).
[[nodiscard]] std::span<const FeaturePointInfo, kNumFeaturePoints> feature_points();
/// Dense index 0..83 of `id` in feature_points(), or nullopt when `id` is not an MPEG-4 point.
[[nodiscard]] std::optional<int> feature_point_index(FeaturePointId id);
/// Parses "3.5"; nullopt when the text is not one of the 84 ids.
[[nodiscard]] std::optional<FeaturePointId> parse_feature_point(std::string_view text);
/// Parses "3.5"; throws std::invalid_argument for an unknown id (for compile-time-known literals).
[[nodiscard]] FeaturePointId fp(std::string_view text);

/// Positions of (some of) the 84 feature points, in face axes or any consistent 2-D/3-D frame.
class FeaturePointSet {
public:
    void set(FeaturePointId id, Vec3 p);
    void clear(FeaturePointId id);
    [[nodiscard]] bool has(FeaturePointId id) const;
    /// Position of `id`; throws InputError naming the point when it is not set.
    [[nodiscard]] Vec3 at(FeaturePointId id) const;
    [[nodiscard]] std::optional<Vec3> get(FeaturePointId id) const;
    [[nodiscard]] int count() const;

private:
    std::array<std::optional<Vec3>, kNumFeaturePoints> points_{};
};

}  // namespace fap
