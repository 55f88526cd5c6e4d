// SPDX-License-Identifier: MIT
// How the head looks, whichever renderer draws it: per-part materials, background, photo texture.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include "player/face_mesh.hpp"

namespace player {

/// Surface look of one Part: sRGB base colour (0..1) and Blinn-Phong highlight.
struct Material {
    std::array<float, 3> color{0.8f, 0.6f, 0.5f};
    float specular = 0.1f;   ///< highlight strength, 0..1
    float shininess = 16.f;  ///< Blinn-Phong exponent
};

/// Per-part materials and the background colour.
struct Look {
    std::array<Material, kNumParts> parts;
    std::array<float, 3> background{0.16f, 0.18f, 0.22f};
};
/// Skin, red lips, white sclera, brown iris, black pupil, dark mouth inside, dark brown hair.
[[nodiscard]] Look default_look();

/// A window on the head's front plane (MPEG-4 face axes, metres, at depth z): what a photo of
/// the head shows.
struct FrontWindow {
    float x0 = 0, y0 = 0, x1 = 0, y1 = 0, z = 0;
};

/// A clone texture bound to the mesh: per-vertex photo UVs and blend weights (see clone.hpp).
struct TextureBinding {
    const std::uint8_t* bgr = nullptr;  ///< tightly packed BGR rows, top row first
    int width = 0;
    int height = 0;
    std::span<const float> uvs;      ///< 2 per vertex, (0,0) = photo top-left
    std::span<const float> weights;  ///< 1 per vertex, 0 = material colour, 1 = photo
    /// The photo's view: a renderer that frames its camera frames this window while the
    /// texture is bound, so the neutral head from the front sits in the picture as in the photo.
    std::optional<FrontWindow> view;
};

}  // namespace player
