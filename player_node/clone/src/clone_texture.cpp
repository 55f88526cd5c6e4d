// SPDX-License-Identifier: MIT
// Clone mode's texture: the photo projected onto the fitted head, and the tones of its parts.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clone_internal.hpp"

namespace player {
namespace {

double smoothstep(double e0, double e1, double x) {
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3 - 2 * t);
}

bool photo_surface(Part p) {
    switch (p) {
        case Part::Skin:
        case Part::Lips:
        case Part::UpperLeftLid:
        case Part::LowerLeftLid:
        case Part::UpperRightLid:
        case Part::LowerRightLid:
        case Part::Brow:
        case Part::Hair:
        case Part::Clothes:
            return true;
        default:
            return false;
    }
}

struct Vec2 {
    double x = 0, y = 0;
};

Vec2 feature_xy(const FaceMesh& head, int group, int index) {
    const std::int32_t v = head.vertex_of(fap::FeaturePointId{static_cast<std::uint8_t>(group),
                                                              static_cast<std::uint8_t>(index)});
    if (v < 0) {
        return {};
    }
    const auto u = static_cast<std::size_t>(v);
    return {head.positions[3 * u], head.positions[3 * u + 1]};
}

std::array<float, 3> median_rgb(std::vector<cv::Vec3b> samples,
                                const std::array<float, 3>& fallback) {
    if (samples.empty()) {
        return fallback;
    }
    std::array<float, 3> out{};
    for (int c = 0; c < 3; ++c) {
        std::vector<int> ch;
        ch.reserve(samples.size());
        for (const auto& s : samples) {
            ch.push_back(s[c]);
        }
        std::nth_element(ch.begin(), ch.begin() + static_cast<std::ptrdiff_t>(ch.size() / 2),
                         ch.end());
        out[static_cast<std::size_t>(2 - c)] = static_cast<float>(ch[ch.size() / 2]) / 255.f;
    }
    return out;
}

}  // namespace

TextureBinding CloneTexture::binding() const {
    return TextureBinding{image.data, image.cols, image.rows, uvs, weights, view};
}

namespace clone_detail {

CloneTexture project_photo(const FaceMesh& fitted, const cv::Mat& photo_bgr,
                           const PhotoFrame& frame, const PhotoSilhouette& person, double iod_px) {
    const std::size_t n = fitted.vertex_count();
    CloneTexture out;
    out.image = photo_bgr.clone();  // clone() is continuous
    out.uvs.resize(2 * n);
    out.weights.assign(n, 0.f);
    const Vec2 eye_l = feature_xy(fitted, 3, 5), eye_r = feature_xy(fitted, 3, 6);
    const Vec2 mouth = feature_xy(fitted, 8, 3);
    const double eye_y = 0.5 * (eye_l.y + eye_r.y);
    std::vector<cv::Vec3b> skin;
    const double w_px = photo_bgr.cols, h_px = photo_bgr.rows;
    for (std::size_t v = 0; v < n; ++v) {
        const double x = fitted.positions[3 * v], y = fitted.positions[3 * v + 1];
        const auto p = frame.to_photo(x, y);
        out.uvs[2 * v] = static_cast<float>(p[0] / w_px);
        out.uvs[2 * v + 1] = static_cast<float>(p[1] / h_px);
        const int px = static_cast<int>(p[0]), py = static_cast<int>(p[1]);
        if (p[0] < 0 || p[1] < 0 || px >= photo_bgr.cols || py >= photo_bgr.rows) {
            continue;
        }
        const Part part = fitted.parts[v];
        // The front projection shows the photo wherever the surface faces the camera; where it
        // turns away the photo holds few pixels of it and the part's tone takes over.
        const double facing = smoothstep(0.05, 0.35, fitted.normals[3 * v + 2]);
        double w = 0;
        if (photo_surface(part)) {
            // Inside the person, fading in over 0.04-0.14 IOD so no background rims the head.
            w = facing *
                smoothstep(0.04 * iod_px, 0.14 * iod_px, person.inside_px.at<float>(py, px));
        } else if (clone_detail::is_eye(part, true) || clone_detail::is_eye(part, false)) {
            // The photo's eye on the eyeball's front: the neutral eye is the photo's, and it
            // turns with the eyeball (the photo shows no eye corners to cut it out by).
            w = facing;
        }
        out.weights[v] = static_cast<float>(w);
        if (part == Part::Skin && w > 0.95 && y < eye_y && y > mouth.y) {
            skin.push_back(photo_bgr.at<cv::Vec3b>(py, px));
        }
    }
    out.skin_rgb = median_rgb(std::move(skin),
                              default_look().parts[static_cast<std::size_t>(Part::Skin)].color);
    // Hair: the person's pixels in a band under the top of the silhouette, above the brows.
    std::vector<cv::Vec3b> hair;
    const auto brow_px = frame.to_photo(0.5 * (eye_l.x + eye_r.x), eye_y);
    for (int y = 0; y < static_cast<int>(brow_px[1] - 0.9 * iod_px) && y < person.mask.rows; ++y) {
        for (int x = 0; x < person.mask.cols; x += 2) {
            const float in = person.inside_px.at<float>(y, x);
            if (in > 0.05 * iod_px && in < 0.3 * iod_px) {
                hair.push_back(photo_bgr.at<cv::Vec3b>(y, x));
            }
        }
    }
    // Clothes: what the photo shows straight under the chin, past the neck (collar, chest).
    std::vector<cv::Vec3b> clothes;
    const Vec2 chin = feature_xy(fitted, 2, 1);
    const auto chin_px = frame.to_photo(chin.x, chin.y);
    const cv::Rect chest = cv::Rect(cv::Point(static_cast<int>(chin_px[0] - 0.8 * iod_px),
                                              static_cast<int>(chin_px[1] + 0.45 * iod_px)),
                                    cv::Point(static_cast<int>(chin_px[0] + 0.8 * iod_px),
                                              static_cast<int>(chin_px[1] + 2.0 * iod_px))) &
                           cv::Rect(0, 0, photo_bgr.cols, photo_bgr.rows);
    for (int y = chest.y; y < chest.y + chest.height; ++y) {
        for (int x = chest.x; x < chest.x + chest.width; x += 2) {
            clothes.push_back(photo_bgr.at<cv::Vec3b>(y, x));
        }
    }
    out.clothes_rgb =
            median_rgb(std::move(clothes),
                       default_look().parts[static_cast<std::size_t>(Part::Clothes)].color);
    out.hair_rgb = median_rgb(std::move(hair),
                              default_look().parts[static_cast<std::size_t>(Part::Hair)].color);
    return out;
}

}  // namespace clone_detail

void apply_clone_tones(Look& look, const CloneTexture& texture) {
    for (Part p : {Part::Skin, Part::UpperLeftLid, Part::LowerLeftLid, Part::UpperRightLid,
                   Part::LowerRightLid}) {
        look.parts[static_cast<std::size_t>(p)].color = texture.skin_rgb;
    }
    look.parts[static_cast<std::size_t>(Part::Hair)].color = texture.hair_rgb;
    look.parts[static_cast<std::size_t>(Part::Clothes)].color = texture.clothes_rgb;
    // The sockets' back: the person's skin in shadow, as the default's is the default skin's.
    const auto& dflt = default_look().parts;
    auto& socket = look.parts[static_cast<std::size_t>(Part::EyeSockets)].color;
    for (std::size_t c = 0; c < 3; ++c) {
        socket[c] = texture.skin_rgb[c] *
                    dflt[static_cast<std::size_t>(Part::EyeSockets)].color[c] /
                    dflt[static_cast<std::size_t>(Part::Skin)].color[c];
    }
}

}  // namespace player
