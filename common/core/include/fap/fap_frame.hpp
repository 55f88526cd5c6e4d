// SPDX-License-Identifier: MIT
// FapFrame: one frame of MPEG-4 facial animation (mask + values), the unit every module exchanges.
#pragma once

#include <array>
#include <bitset>
#include <cstdint>
#include <string>
#include <vector>

#include "fap/fap_table.hpp"

namespace fap {

/// FAP 1: two visemes blended. blend 63 = pure select1, 0 = pure select2.
struct Viseme {
    std::uint8_t select1 = 0;  ///< 0..14
    std::uint8_t select2 = 0;  ///< 0..14
    std::uint8_t blend = 0;    ///< 0..63
    bool def = false;
    friend bool operator==(const Viseme&, const Viseme&) = default;
};

/// FAP 2: two expressions with intensities.
struct Expression {
    std::uint8_t select1 = 0;     ///< 0..6
    std::uint8_t intensity1 = 0;  ///< 0..63
    std::uint8_t select2 = 0;     ///< 0..6
    std::uint8_t intensity2 = 0;  ///< 0..63
    bool init_face = false;
    bool def = false;
    friend bool operator==(const Expression&, const Expression&) = default;
};

/// One animation frame. `mask` bit i and `values[i]` belong to FAP i+1. values[0] and values[1]
/// are unused (FAP 1 and 2 live in `viseme` and `expression`). Unmasked values are 0.
struct FapFrame {
    std::uint32_t frame_number = 0;
    std::int64_t timestamp_ns = 0;  ///< source time of the frame
    std::bitset<kNumFaps> mask;
    std::array<std::int32_t, kNumFaps> values{};
    Viseme viseme;
    Expression expression;

    [[nodiscard]] bool has(int fap) const;            ///< fap in 1..68
    [[nodiscard]] std::int32_t value(int fap) const;  ///< 0 when unmasked
    void set(int fap, std::int32_t v);  ///< masks it; FAP 1/2 use set_viseme/set_expression
    void clear(int fap);                ///< unmasks, zeroes
    void set_viseme(const Viseme& v);
    void set_expression(const Expression& e);
    [[nodiscard]] int count() const { return static_cast<int>(mask.count()); }

    friend bool operator==(const FapFrame&, const FapFrame&) = default;
};

/// Human-readable range problems of `frame` against the FAP table (value beyond the table's
/// reachable range, a negative unidirectional FAP, viseme/expression fields out of range).
/// Empty when the frame is fine.
[[nodiscard]] std::vector<std::string> range_violations(const FapFrame& frame);

/// Clamps every field range_violations would name into its range (what a receiver does with
/// a frame from the network before it deforms a face with it); returns how many fields changed.
int clamp_to_table(FapFrame& frame);

}  // namespace fap
