// SPDX-License-Identifier: MIT
// Clone mode: maps a frontal photo onto the head's front through its MPEG-4 feature points.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "fap/texture_points.hpp"
#include "player/face_mesh.hpp"
#include "player/look.hpp"

namespace player {

using fap::TexturePoints;  // the photo's points: the tracker/player contract in fap_core

/// A photo bound to a mesh: per-vertex photo UVs and blend weights, plus the photo's skin tone
/// so the untextured rest of the head matches the face.
struct CloneTexture {
    cv::Mat image;               ///< BGR photo, CV_8UC3, continuous
    std::vector<float> uvs;      ///< 2 per vertex; (0,0) = photo top-left, (1,1) = bottom-right
    std::vector<float> weights;  ///< 1 per vertex; 1 = photo, 0 = material colour
    std::array<float, 3> skin_rgb{};  ///< median photo colour of the textured skin, sRGB 0..1
    int matched_points = 0;           ///< feature points used for the warp

    /// View for Renderer::set_texture (valid while *this lives).
    [[nodiscard]] TextureBinding binding() const;
};

/// Fits a thin-plate spline from the neutral mesh's orthographic front projection of its
/// feature points to their photo pixels, then gives every vertex a photo UV. Skin, lips, lids and
/// brows facing the camera get weight 1 inside the face's feature-point hull, fading to 0 a
/// little outside it; eyes, mouth inside, teeth, tongue and hair keep their materials.
/// Throws fap::InputError when fewer than 6 of the points exist on both the mesh and the photo,
/// when the pupils (3.5, 3.6) or mouth corners (8.3, 8.4) are missing, or when the photo's size
/// differs from the JSON's width/height.
[[nodiscard]] CloneTexture make_clone_texture(const FaceMesh& neutral, const cv::Mat& photo_bgr,
                                              const TexturePoints& points);

/// Skin, lids and brows take the photo's skin tone (hair and inner mouth keep theirs).
void apply_skin_tone(Look& look, const std::array<float, 3>& skin_rgb);

}  // namespace player
