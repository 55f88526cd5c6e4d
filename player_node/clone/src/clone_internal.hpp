// SPDX-License-Identifier: MIT
// The two halves of make_clone: the photo's silhouette (clone_fit.cpp) and the projection of the
// photo onto the fitted head (clone_texture.cpp).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "player/clone.hpp"

namespace player::clone_detail {

/// Where the person is in the photo: `mask` CV_8U (255 = head, hair, neck or shoulders), and
/// `inside_px` CV_32F, each pixel's distance to the nearest background pixel (0 outside).
struct PhotoSilhouette {
    cv::Mat mask;
    cv::Mat inside_px;
};

/// GrabCut seeded by the feature points: their hull is the person, a head-sized ellipse around
/// them probably is, the rest of a crop around the head probably is not. Keeps the part
/// connected to the face, holes filled.
[[nodiscard]] PhotoSilhouette segment_person(const cv::Mat& photo_bgr,
                                             const std::vector<cv::Point2f>& face_points,
                                             double iod_px);

/// UVs, weights and tones of a head already fitted to the photo (see make_clone).
[[nodiscard]] CloneTexture project_photo(const FaceMesh& fitted, const cv::Mat& photo_bgr,
                                         const PhotoFrame& frame, const PhotoSilhouette& person,
                                         double iod_px);

}  // namespace player::clone_detail
