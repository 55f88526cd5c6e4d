// SPDX-License-Identifier: MIT
// Shared by the evaluation tools: JSON numbers that may be NaN, and atomic JSON output.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "fap/atomic_output.hpp"

namespace fap::tools {

/// `v` as JSON, or null when it is NaN (no data).
inline nlohmann::ordered_json number_or_null(double v) {
    return std::isnan(v) ? nlohmann::ordered_json() : nlohmann::ordered_json(v);
}

/// Writes `j` (2-space indented) to `path` through fap::write_file_atomically.
/// Throws fap::InputError naming the path when it cannot be written.
inline void write_json_atomic(const std::string& path, const nlohmann::ordered_json& j) {
    fap::write_file_atomically(path, j.dump(2) + "\n");
}

}  // namespace fap::tools
