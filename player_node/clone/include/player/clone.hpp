// SPDX-License-Identifier: MIT
// Clone mode: the neutral head fitted to a frontal photo of a person, and the photo bound to it.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "fap/texture_points.hpp"
#include "player/face_mesh.hpp"
#include "player/look.hpp"

namespace player {

using fap::TexturePoints;  // the photo's points: the tracker/player contract in fap_core

/// Photo pixels (x right, y down) <-> the head's front plane (x = the face's left, y up), a
/// similarity with the y flip: model = [a b; b -a] * pixel + t.
struct PhotoFrame {
    double a = 1, b = 0, tx = 0, ty = 0;

    [[nodiscard]] std::array<double, 2> to_model(double px, double py) const;
    [[nodiscard]] std::array<double, 2> to_photo(double mx, double my) const;
    /// Metres per photo pixel.
    [[nodiscard]] double scale() const;
};

/// The photo bound to a (fitted) head: per-vertex photo UVs and blend weights, and the photo's
/// skin and hair tones for the parts the photo does not show (sides and back of the head).
struct CloneTexture {
    cv::Mat image;               ///< BGR photo, CV_8UC3, continuous
    std::vector<float> uvs;      ///< 2 per vertex; (0,0) = photo top-left, (1,1) = bottom-right
    std::vector<float> weights;  ///< 1 per vertex; 1 = photo, 0 = material colour
    std::array<float, 3> skin_rgb{};    ///< median photo colour of the textured skin, sRGB 0..1
    std::array<float, 3> sclera_rgb{};  ///< the photo's eye whites (their brightest third's median)
    std::array<float, 3> hair_rgb{};    ///< median photo colour at the top of the head
    std::array<float, 3> clothes_rgb{};  ///< median photo colour under the chin
    int matched_points = 0;              ///< feature points the head was fitted to
    FrontWindow view;                    ///< the photo's field of view on the fitted head

    /// View for Renderer::set_texture (valid while *this lives).
    [[nodiscard]] TextureBinding binding() const;
};

/// A person's clone: the neutral head reshaped so that, seen from the front, its feature points
/// and outline lie where the photo's do, and the photo projected onto it.
struct Clone {
    FaceMesh head;  ///< the fitted neutral head (normals recomputed); animate this one
    CloneTexture texture;
    PhotoFrame frame;  ///< photo pixels -> the fitted head's front plane
};

/// Fits `generic` to the photo and projects the photo onto it:
/// 1. a similarity from the photo's feature points onto the head's (front projection);
/// 2. the head's silhouette (skull, hair, ears, jaw) from a GrabCut segmentation of the photo,
///    sampled on rays from the face centre;
/// 3. a thin-plate spline in the front plane that takes every matched feature point and the
///    silhouette onto the photo's, applied to all vertices (depth kept); eyeballs move rigidly
///    with their pupils, so they stay spheres that rotate;
/// 4. every vertex's UV is its fitted front position in the photo, so the neutral head seen
///    from the front shows the photo. Skin, lips, lids, brows, hair and the eyes inside the
///    photo's eye openings take the photo (weight fading at the silhouette and where the surface
///    turns away); the mouth inside, teeth and tongue keep their materials.
/// Throws fap::InputError when fewer than 6 of the points exist on both the mesh and the photo,
/// when the pupils (3.5, 3.6) or mouth corners (8.3, 8.4) are missing, or when the photo's size
/// differs from the JSON's width/height.
[[nodiscard]] Clone make_clone(const FaceMesh& generic, const cv::Mat& photo_bgr,
                               const TexturePoints& points);

/// Skin and lids take the photo's skin tone, the eye whites, hair and clothes theirs (inner mouth,
/// irises and pupils keep their materials).
void apply_clone_tones(Look& look, const CloneTexture& texture);

}  // namespace player
