// SPDX-License-Identifier: MIT
// Conditions as families: each photometric or coding condition is a range of settings, drawn at
// random with a seed, so the harness reports a family's worst case and 90th percentile rather
// than one setting a tracker could have been tuned against.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "degraded_video.hpp"

namespace tracker::test {

struct ConditionFamily {
    std::string name;  ///< on the command line and in the tables
    std::string what;  ///< the range, in words
    int distinct = 0;  ///< how many different draws it has (0: unlimited)
};

/// The families, in table order (the last, "pair", combines two others).
const std::vector<ConditionFamily>& condition_families();

/// Draw `draw` (0-based) of family `family` under `seed`: a Drawn Degradation named
/// "<family>.<draw>" whose `what` gives the settings drawn. The same arguments give the same
/// settings on every machine (std::mt19937_64). Throws std::invalid_argument for an unknown family.
[[nodiscard]] Degradation draw_condition(const std::string& family, std::uint64_t seed, int draw);

/// The settings in words ("exposure x1.30 -45, gamma 1.80, H.264 qp 41").
[[nodiscard]] std::string describe(const DrawnSettings& s);

}  // namespace tracker::test
