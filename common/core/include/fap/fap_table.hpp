// SPDX-License-Identifier: MIT
// The MPEG-4 FAP table (ISO/IEC 14496-2): all 68 facial animation parameters as constexpr data.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace fap {

inline constexpr int kNumFaps = 68;  ///< FAP numbers run 1..68
inline constexpr int kNumFapGroups = 10;

/// Facial Animation Parameter Units. Translations are in fractions (1/1024) of neutral-face
/// distances; rotations are in AU = 1e-5 rad. `None` is used by the high-level FAPs 1 and 2.
enum class FapuKind : std::uint8_t { IRISD, ES, ENS, MNS, MW, AU, None };

/// How a positive FAP value moves its feature point or part.
enum class FapMotion : std::uint8_t {
    HighLevel,    ///< FAP 1 viseme / FAP 2 expression
    Translation,  ///< along `direction`
    Rotation,     ///< right-handed rotation about `direction` (the axis)
    Dilation,     ///< pupil grows (29, 30); direction is zero
    Roll,         ///< tongue rolls into a U (47); direction is the bend, +y
};

/// A 3-vector in MPEG-4 face axes: +x to the face's own left, +y up, +z out of the face.
struct Vec3 {
    double x = 0, y = 0, z = 0;
    friend constexpr bool operator==(const Vec3&, const Vec3&) = default;
};

/// One row of the FAP table.
struct FapInfo {
    int number;             ///< 1..68
    std::string_view name;  ///< e.g. "open_jaw"
    FapuKind unit;
    bool bidirectional;  ///< false: only values >= 0 are meaningful
    FapMotion motion;
    Vec3 direction;                  ///< unit vector (translation) or axis (rotation), face axes
    int group;                       ///< 1..10, the bitstream mask groups
    std::string_view feature_point;  ///< "2.1"; empty for FAP 1/2; "3.5" etc. for rigid parts
    int quant_step;                  ///< per-FAP quantisation step QP (step = QP * fap_quant)
    int i_range;                     ///< default I-frame range of the quantised symbol, +-i_range
    int p_range;                     ///< default P-frame range of the quantised difference
    std::string_view description;

    /// Largest |value| the default coder range can carry: i_range * quant_step.
    [[nodiscard]] constexpr int max_abs_value() const { return i_range * quant_step; }
    /// Smallest legal value: 0 for unidirectional FAPs, -max_abs_value() otherwise.
    [[nodiscard]] constexpr int min_value() const { return bidirectional ? -max_abs_value() : 0; }
};

/// The whole table, index i = FAP i+1.
[[nodiscard]] std::span<const FapInfo, kNumFaps> fap_table();
/// Row of FAP `number`; throws std::out_of_range unless 1 <= number <= 68.
[[nodiscard]] const FapInfo& fap_info(int number);
/// FAP number for an exact name ("open_jaw" -> 3), or nullopt.
[[nodiscard]] std::optional<int> fap_number(std::string_view name);
/// First and last FAP of mask group g (1..10), e.g. group 2 -> {3, 18}.
[[nodiscard]] std::pair<int, int> fap_group_range(int group);
/// "IRISD", "ES", ... for messages and JSON.
[[nodiscard]] std::string_view to_string(FapuKind unit);

/// The 14 visemes of FAP 1 (0 = none), and the 6 expressions of FAP 2 (0 = neutral).
inline constexpr int kNumVisemes = 15;
inline constexpr int kNumExpressions = 7;
[[nodiscard]] std::string_view viseme_name(int select);  ///< "PP", "FF", ... ; throws out_of_range
[[nodiscard]] std::string_view expression_name(int select);  ///< "joy", ... ; throws out_of_range

}  // namespace fap
