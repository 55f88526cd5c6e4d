// SPDX-License-Identifier: MIT
// A face band's mirror axis: where, along the eye line, a band of the face (the mouth, the nose,
// the eyes) is most like its own mirror image. auto_init centres the mouth box on it, and the
// head model reads the neutral face's own turn from the nose's axis against the eyes'.
#pragma once

#include <opencv2/core.hpp>

namespace tracker::detail {

/// A band of the face in eye-line coordinates: u along the eyes (image left to right), v down,
/// both in units of the eye distance d from an origin between the eyes.
struct MirrorBand {
    float top = 0;         ///< the band's top, d along v
    float bottom = 0;      ///< its bottom, d along v
    float half_width = 0;  ///< d along u each side of the origin
    float max_offset = 0;  ///< candidate axes within this (d) of the origin
    float reach = 0;       ///< d compared each side of a candidate; 0: as far as the band allows
    float scale = 60;      ///< canonical pixels per d
    float blur = 1.5f;     ///< Gaussian sigma, canonical pixels
    bool both_gradients = false;  ///< compare the horizontal gradient (mirrored) as well
    bool subpixel = false;        ///< refine the best axis between candidates
};

/// The band's mirror axis: its offset from `origin` along u, in units of d, and whether it lies
/// inside the search (an axis at the search's edge found no symmetry there). The band is resampled
/// upright at the band's scale and blurred first, so sensor noise and 8x8 blocks matter little;
/// gradients (the vertical one: lip lines, nostrils, lids) make a light from one side matter
/// little.
struct MirrorAxis {
    float offset = 0;
    bool inside = false;
};
[[nodiscard]] MirrorAxis mirror_axis(const cv::Mat& gray, cv::Point2f origin, cv::Point2f u,
                                     cv::Point2f v, float d, const MirrorBand& band);

}  // namespace tracker::detail
