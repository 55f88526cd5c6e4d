// SPDX-License-Identifier: MIT
// What the render benchmarks draw: a talking animation, on the built-in head or on the clone of
// the astronaut photo (shared data), set up as player_node sets them up.
#pragma once

#include <cmath>
#include <cstdint>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "fap/fap_frame.hpp"
#include "fap/texture_points.hpp"
#include "player/clone.hpp"
#include "player/deformer.hpp"
#include "player/head_model.hpp"
#include "player/offscreen_renderer.hpp"
#include "player/render_lod.hpp"

namespace bench {

/// A talking-ish frame: jaw, lips, brows and a blink that change with `i`.
inline fap::FapFrame talking_frame(int i) {
    fap::FapFrame f;
    const double t = i * 0.2;
    f.set(3, static_cast<std::int32_t>(200 + 200 * std::sin(t)));
    f.set(4, static_cast<std::int32_t>(-80 * (1 + std::sin(t))));
    f.set(5, static_cast<std::int32_t>(-150 * (1 + std::sin(t))));
    f.set(31, static_cast<std::int32_t>(150 * std::sin(0.5 * t)));
    f.set(32, static_cast<std::int32_t>(150 * std::sin(0.5 * t)));
    f.set(19, i % 40 < 3 ? 1000 : 0);
    f.set(20, i % 40 < 3 ? 1000 : 0);
    f.set(48, static_cast<std::int32_t>(4000 * std::sin(0.3 * t)));
    return f;
}

/// The clone of the astronaut photo (shared data), or nullopt when the data is absent.
inline std::optional<player::Clone> astronaut_clone() {
    const cv::Mat photo = cv::imread(FAP_SHARED_DATA "/faces/astronaut.png", cv::IMREAD_COLOR);
    if (photo.empty()) {
        return std::nullopt;
    }
    return player::make_clone(player::make_default_head(), photo,
                              fap::read_texture_points(FAP_TEST_DATA "/astronaut_points.json"));
}

/// Gives `renderer` the head's triangles as player_node does: through the render LOD when `lod`
/// (a clone's keeping its photo's UVs and weights), the still ones (shoulders) drawn once when
/// they cover enough; and the clone's photo.
inline void draw_as_player(player::OffscreenRenderer& renderer, const player::FaceMesh& head,
                           const player::Deformer& deformer, bool lod,
                           const std::optional<player::Clone>& person) {
    renderer.set_mesh(head);
    const std::optional<player::TextureBinding> photo =
            person ? std::optional(person->texture.binding()) : std::nullopt;
    const player::DrawLists lists = player::make_draw_lists(head, deformer, photo, lod);
    renderer.set_draw_indices(lists.moving, lists.still);
    if (photo) {
        renderer.set_texture(*photo);
    }
}

}  // namespace bench
