// SPDX-License-Identifier: MIT
// The texture-points JSON: a photo's MPEG-4 feature points in pixels. The contract between the
// tracker (--points-out writes it) and the player (clone mode reads it); owned by neither.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "fap/feature_points.hpp"

namespace fap {

/// Where the MPEG-4 feature points lie in a frontal photo. Schema (all coordinates in photo
/// pixels, origin top-left, x right, y down):
///   {"image": "photo.png", "width": 512, "height": 512,
///    "points": {"3.5": [x, y], "3.6": [x, y], ...}}
/// `image` is informational (may be empty).
struct TexturePoints {
    std::string image;
    int width = 0;
    int height = 0;
    FeaturePointSet points;  ///< x, y in pixels; z = 0
};

/// Parses the JSON text. Throws InputError naming `source`, the key and what was expected
/// (unknown feature point id, non-numeric or out-of-image coordinate, missing width/height).
[[nodiscard]] TexturePoints parse_texture_points(std::string_view json_text,
                                                 const std::string& source);
/// Reads and parses a file; throws InputError when it cannot be read or parsed.
[[nodiscard]] TexturePoints read_texture_points(const std::filesystem::path& path);
/// The JSON text for `points` (2-space indented, points in canonical FP order).
[[nodiscard]] std::string format_texture_points(const TexturePoints& points);
/// Writes format_texture_points(points) through an AtomicFile; throws InputError naming `path`.
void write_texture_points(const std::filesystem::path& path, const TexturePoints& points);

}  // namespace fap
