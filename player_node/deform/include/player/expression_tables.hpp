// SPDX-License-Identifier: MIT
// The player's viseme (FAP 1) and expression (FAP 2) tables as low-level FAP vectors.
#pragma once

#include <array>
#include <cstdint>

#include "fap/fap_frame.hpp"

namespace player {

/// Sparse low-level FAP vector: up to 24 (fap, value) pairs, fap 0 ends the list.
struct FapVector {
    struct Entry {
        std::uint8_t fap;  ///< 3..68, 0 = end
        std::int16_t value;
    };
    std::array<Entry, 24> entries{};
};

/// Low-level FAPs of viseme `select` (0 = none, 1..14 = PP .. ou) at full strength.
/// Throws std::out_of_range outside 0..14.
[[nodiscard]] const FapVector& viseme_faps(int select);
/// Low-level FAPs of expression `select` (0 = neutral, 1..6 = joy .. surprise) at intensity 63.
/// Throws std::out_of_range outside 0..6.
[[nodiscard]] const FapVector& expression_faps(int select);

/// Adds FAP 1 and FAP 2 of `frame` (when masked) into `values` (index = FAP number): the visemes
/// mixed as blend/63 * select1 + (1 - blend/63) * select2, the expressions as
/// intensity1/63 * select1 + intensity2/63 * select2. Out-of-range selects are ignored.
void add_high_level_faps(const fap::FapFrame& frame, std::array<double, fap::kNumFaps + 1>& values);

}  // namespace player
