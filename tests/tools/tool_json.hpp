// SPDX-License-Identifier: MIT
// Shared by the evaluation tools: JSON numbers that may be NaN, and atomic JSON output.
#pragma once

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace fap::tools {

/// `v` as JSON, or null when it is NaN (no data).
inline nlohmann::ordered_json number_or_null(double v) {
    return std::isnan(v) ? nlohmann::ordered_json() : nlohmann::ordered_json(v);
}

/// Writes `j` (2-space indented) to `path` through "<path>.partial", renamed when complete.
/// Throws std::runtime_error naming the path when it cannot be written.
inline void write_json_atomic(const std::string& path, const nlohmann::ordered_json& j) {
    const std::string tmp = path + ".partial";
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    out.close();
    if (!out || std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        throw std::runtime_error("cannot write --json '" + path + "'");
    }
}

}  // namespace fap::tools
