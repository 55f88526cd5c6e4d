// SPDX-License-Identifier: MIT
// --points-out through fap_core's texture-points writer, the schema the player reads.
#include "points_out.hpp"

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/texture_points.hpp"

namespace tracker::app {

fap::FeaturePointSet photo_points(const FaceTracker& tracker) {
    fap::FeaturePointSet s = tracker.neutral_points();
    const TrackResult& neutral = tracker.neutral();
    for (std::size_t c = 0; c < neutral.eye_corners.size(); ++c) {
        if (const auto& p = neutral.eye_corners[c]) {
            s.set(feature_point_of(static_cast<EyeCorner>(c)), fap::Vec3{p->x, p->y, 0});
        }
    }
    if (neutral.nose_tip) {
        s.set(fap::FeaturePointId{9, 3}, fap::Vec3{neutral.nose_tip->x, neutral.nose_tip->y, 0});
    }
    return s;
}

std::string format_points_json(const fap::FeaturePointSet& neutral, cv::Size size,
                               const std::string& image_name) {
    fap::TexturePoints tp;
    tp.image = image_name;
    tp.width = size.width;
    tp.height = size.height;
    for (const auto& info : fap::feature_points()) {
        const auto p = neutral.get(info.id);
        // The player rejects points outside the image.
        if (!p || p->x < 0 || p->y < 0 || p->x > size.width - 1 || p->y > size.height - 1) {
            continue;
        }
        // Two decimals: sub-pixel is meaningful, more is noise.
        tp.points.set(info.id, {std::round(p->x * 100) / 100, std::round(p->y * 100) / 100, 0});
    }
    return fap::format_texture_points(tp);
}

std::filesystem::path neutral_image_path(const std::filesystem::path& points_json) {
    std::filesystem::path img = points_json;
    img.replace_filename(points_json.stem().string() + "_neutral.png");
    return img;
}

PointsOutWriter::PointsOutWriter(const std::filesystem::path& points_json,
                                 const fap::FeaturePointSet& neutral, const cv::Mat& neutral_bgr)
    : image_(neutral_image_path(points_json)), json_(points_json) {
    const std::filesystem::path& img = image_.target();
    bool ok = false;
    try {
        ok = cv::imwrite(image_.temp_path().string(), neutral_bgr);
    } catch (const cv::Exception& e) {
        throw fap::InputError("cannot write '" + img.string() + "': " + e.what());
    }
    if (!ok) {
        throw fap::InputError("cannot write '" + img.string() + "': PNG encoding failed");
    }
    json_.stream() << format_points_json(neutral, neutral_bgr.size(), img.filename().string());
}

void PointsOutWriter::finish() { json_.finish(); }

void PointsOutWriter::commit() {
    image_.commit();
    json_.commit();
}

void write_points_out(const std::filesystem::path& points_json, const fap::FeaturePointSet& neutral,
                      const cv::Mat& neutral_bgr) {
    PointsOutWriter w(points_json, neutral, neutral_bgr);
    w.finish();
    w.commit();
}

}  // namespace tracker::app
