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

/// One eye's opening on the fitted head's front plane: from the inner corner to the outer one,
/// each lid a parabola through both corners and its feature point over the pupil (3.1 / 3.3).
/// A clone's eyeball shows the photo only inside it: the photo's lids and corners painted on the
/// eyeball came into view as the eye turned, under and beside the real lids.
class EyeOpening {
public:
    EyeOpening(const FaceMesh& head, bool left) {
        const auto mapped = [&](int index) {
            return head.vertex_of(fap::FeaturePointId{3, static_cast<std::uint8_t>(index)}) >= 0;
        };
        const int inner = left ? 11 : 8, outer = left ? 7 : 12, top = left ? 1 : 2,
                  bottom = left ? 3 : 4;
        if (!mapped(inner) || !mapped(outer) || !mapped(top) || !mapped(bottom)) {
            return;
        }
        inner_ = feature_xy(head, 3, inner);
        const Vec2 o = feature_xy(head, 3, outer);
        length_ = std::hypot(o.x - inner_.x, o.y - inner_.y);
        if (!(length_ > 0)) {
            return;
        }
        valid_ = true;
        along_ = {(o.x - inner_.x) / length_, (o.y - inner_.y) / length_};
        up_ = along_.x >= 0 ? Vec2{-along_.y, along_.x} : Vec2{along_.y, -along_.x};
        top_ = local(feature_xy(head, 3, top));
        bottom_ = local(feature_xy(head, 3, bottom));
    }
    [[nodiscard]] bool valid() const { return valid_; }
    /// How far `p` lies inside the opening (model units; negative outside): the least of its
    /// distances to either corner's end and to either lid, across the corner line.
    [[nodiscard]] double depth(Vec2 p) const {
        const Vec2 q = local(p);
        const double u = q.x / length_;
        return std::min({q.x, length_ - q.x, lid(top_, u) - q.y, q.y - lid(bottom_, u)});
    }

private:
    [[nodiscard]] Vec2 local(Vec2 p) const {
        const double dx = p.x - inner_.x, dy = p.y - inner_.y;
        return {dx * along_.x + dy * along_.y, dx * up_.x + dy * up_.y};
    }
    /// The lid through the corners and `at`, over the fraction `u` of the corner line.
    [[nodiscard]] double lid(Vec2 at, double u) const {
        const double ua = std::clamp(at.x / length_, 0.1, 0.9);
        return at.y * u * (1 - u) / (ua * (1 - ua));
    }

    bool valid_ = false;
    Vec2 inner_, along_, up_, top_, bottom_;
    double length_ = 0;
};

/// The photo's sclera: the brightest third of its pixels inside both eye openings (the rest is
/// iris, pupil and lashes), their median; the default's white when no opening is known.
std::array<float, 3> sclera_tone(const cv::Mat& photo_bgr, const PhotoFrame& frame,
                                 const std::array<EyeOpening, 2>& openings, Vec2 eye_l, Vec2 eye_r,
                                 double iod_px) {
    std::vector<cv::Vec3b> inside;
    for (std::size_t e = 0; e < 2; ++e) {
        if (!openings[e].valid()) {
            continue;
        }
        const Vec2 pupil = e == 0 ? eye_l : eye_r;
        const auto c = frame.to_photo(pupil.x, pupil.y);
        const int r = static_cast<int>(std::ceil(0.45 * iod_px));
        for (int py = std::max(0, static_cast<int>(c[1]) - r);
             py <= std::min(photo_bgr.rows - 1, static_cast<int>(c[1]) + r); ++py) {
            for (int px = std::max(0, static_cast<int>(c[0]) - r);
                 px <= std::min(photo_bgr.cols - 1, static_cast<int>(c[0]) + r); ++px) {
                const auto m = frame.to_model(px, py);
                if (openings[e].depth({m[0], m[1]}) > 0) {
                    inside.push_back(photo_bgr.at<cv::Vec3b>(py, px));
                }
            }
        }
    }
    const auto luma = [](const cv::Vec3b& p) { return 0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2]; };
    std::sort(inside.begin(), inside.end(),
              [&](const cv::Vec3b& a, const cv::Vec3b& b) { return luma(a) > luma(b); });
    inside.resize(inside.size() / 3);
    return median_rgb(std::move(inside),
                      default_look().parts[static_cast<std::size_t>(Part::LeftEyeWhite)].color);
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
    const std::array<EyeOpening, 2> openings{EyeOpening(fitted, true), EyeOpening(fitted, false)};
    // The eyeball's photo fades out over this much (model units) inside the opening's edge.
    const double es = std::hypot(eye_l.x - eye_r.x, eye_l.y - eye_r.y);
    const double eye_fade = 0.03 * es;
    // Each iris's radius: half its lids' opening over the pupil (MPEG-4's IRISD0), at least a
    // generic eye's.
    std::array<double, 2> iris_radius{};
    for (std::size_t e = 0; e < 2; ++e) {
        const Vec2 top = feature_xy(fitted, 3, e == 0 ? 1 : 2);
        const Vec2 bottom = feature_xy(fitted, 3, e == 0 ? 3 : 4);
        iris_radius[e] = std::max(0.07 * es, 0.5 * std::hypot(top.x - bottom.x, top.y - bottom.y));
    }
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
        } else if (is_eyeball(part, true) || is_eyeball(part, false)) {
            // The photo's iris inside the opening, turning with the eyeball; elsewhere the
            // sclera's tone. The photo past the iris is the sclera with the lids' shadows and,
            // near the corners, the canthi: turned with the eyeball they slid with it, and so
            // did a tracker's eye corners. The mesh's own iris and pupil take the photo
            // wherever it is inside the opening (their material is a generic brown).
            const std::size_t e = is_eyeball(part, true) ? 0 : 1;
            const Vec2 pupil = e == 0 ? eye_l : eye_r;
            const double from_pupil = std::hypot(x - pupil.x, y - pupil.y);
            const double r = iris_radius[e];
            const bool sclera = part == Part::LeftEyeWhite || part == Part::RightEyeWhite;
            w = openings[e].valid()
                        ? facing * smoothstep(0, eye_fade, openings[e].depth({x, y})) *
                                  (sclera ? 1 - smoothstep(1.1 * r, 1.5 * r, from_pupil) : 1.0)
                        : facing;
        }
        out.weights[v] = static_cast<float>(w);
        if (part == Part::Skin && w > 0.95 && y < eye_y && y > mouth.y) {
            skin.push_back(photo_bgr.at<cv::Vec3b>(py, px));
        }
    }
    out.skin_rgb = median_rgb(std::move(skin),
                              default_look().parts[static_cast<std::size_t>(Part::Skin)].color);
    out.sclera_rgb = sclera_tone(photo_bgr, frame, openings, eye_l, eye_r, iod_px);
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
    for (Part p : {Part::LeftEyeWhite, Part::RightEyeWhite}) {
        look.parts[static_cast<std::size_t>(p)].color = texture.sclera_rgb;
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
