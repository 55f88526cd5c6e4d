// SPDX-License-Identifier: MIT
// --points-out: the neutral face's feature points in the texture-points JSON schema.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "fap/atomic_output.hpp"
#include "fap/feature_points.hpp"
#include "tracker/face_tracker.hpp"

namespace tracker::app {

/// The neutral face as a photo's feature points: the tracked points, and the eye corners
/// (3.7, 3.8, 3.11, 3.12) and the nose tip (9.3) the head pose rests on, where the init frame
/// matched them. A clone's eye openings end at the photo's own corners only with them.
[[nodiscard]] fap::FeaturePointSet photo_points(const FaceTracker& tracker);

/// The texture-points JSON (fap/texture_points.hpp schema: image, width, height,
/// points {"3.5": [x, y], ...} in image pixels) for `neutral` on an image of `size`.
/// Points outside the image are left out (the player rejects them).
[[nodiscard]] std::string format_points_json(const fap::FeaturePointSet& neutral, cv::Size size,
                                             const std::string& image_name);

/// The neutral frame's file name next to `points_json`: "pts.json" -> "pts_neutral.png".
[[nodiscard]] std::filesystem::path neutral_image_path(const std::filesystem::path& points_json);

/// The neutral frame image (PNG, next to the JSON) and the JSON referencing it, written to
/// temporaries by the constructor, checked by finish() and put in place by commit(). Throws
/// fap::InputError naming the file that could not be written.
class PointsOutWriter {
public:
    PointsOutWriter(const std::filesystem::path& points_json, const fap::FeaturePointSet& neutral,
                    const cv::Mat& neutral_bgr);
    void finish();
    void commit();

private:
    fap::AtomicOutput image_;
    fap::AtomicFile json_;
};

/// PointsOutWriter(...), finished and committed.
void write_points_out(const std::filesystem::path& points_json, const fap::FeaturePointSet& neutral,
                      const cv::Mat& neutral_bgr);

}  // namespace tracker::app
