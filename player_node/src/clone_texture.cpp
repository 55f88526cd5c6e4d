// SPDX-License-Identifier: MIT
// Thin-plate-spline photo warp and per-vertex UV/weight generation for clone mode.
#include "player/clone_texture.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "fap/error.hpp"

namespace player {
namespace {

/// f(p) = a0 + a1 x + a2 y + sum_i w_i U(|p - c_i|), U(r) = r^2 log r, per output coordinate.
class ThinPlateSpline {
public:
    ThinPlateSpline(const std::vector<Eigen::Vector2d>& from,
                    const std::vector<Eigen::Vector2d>& to, double regularisation)
        : centres_(from) {
        const auto n = static_cast<Eigen::Index>(from.size());
        Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n + 3, n + 3);
        Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n + 3, 2);
        for (Eigen::Index i = 0; i < n; ++i) {
            const auto ui = static_cast<std::size_t>(i);
            for (Eigen::Index j = 0; j < n; ++j) {
                a(i, j) = kernel((from[ui] - from[static_cast<std::size_t>(j)]).norm());
            }
            a(i, i) += regularisation;
            a(i, n) = 1;
            a(i, n + 1) = from[ui].x();
            a(i, n + 2) = from[ui].y();
            a(n, i) = 1;
            a(n + 1, i) = from[ui].x();
            a(n + 2, i) = from[ui].y();
            b(i, 0) = to[ui].x();
            b(i, 1) = to[ui].y();
        }
        coeffs_ = a.fullPivLu().solve(b);
    }

    [[nodiscard]] Eigen::Vector2d operator()(const Eigen::Vector2d& p) const {
        const auto n = static_cast<Eigen::Index>(centres_.size());
        Eigen::Vector2d out = coeffs_.row(n).transpose() + coeffs_.row(n + 1).transpose() * p.x() +
                              coeffs_.row(n + 2).transpose() * p.y();
        for (Eigen::Index i = 0; i < n; ++i) {
            out += coeffs_.row(i).transpose() *
                   kernel((p - centres_[static_cast<std::size_t>(i)]).norm());
        }
        return out;
    }

private:
    static double kernel(double r) { return r > 1e-12 ? r * r * std::log(r) : 0.0; }
    std::vector<Eigen::Vector2d> centres_;
    Eigen::MatrixXd coeffs_;
};

bool textured_part(Part p) {
    switch (p) {
        case Part::Skin:
        case Part::Lips:
        case Part::UpperLeftLid:
        case Part::LowerLeftLid:
        case Part::UpperRightLid:
        case Part::LowerRightLid:
        case Part::Brow:
            return true;
        default:
            return false;
    }
}

double smoothstep(double e0, double e1, double x) {
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3 - 2 * t);
}

}  // namespace

TextureBinding CloneTexture::binding() const {
    return TextureBinding{image.data, image.cols, image.rows, uvs, weights};
}

CloneTexture make_clone_texture(const FaceMesh& neutral, const cv::Mat& photo_bgr,
                                const TexturePoints& points) {
    if (photo_bgr.empty() || photo_bgr.type() != CV_8UC3) {
        throw fap::InputError("clone texture: the photo must be a 3-channel 8-bit image");
    }
    if (photo_bgr.cols != points.width || photo_bgr.rows != points.height) {
        throw fap::InputError("clone texture: the photo is " + std::to_string(photo_bgr.cols) +
                              "x" + std::to_string(photo_bgr.rows) +
                              " but the texture points say " + std::to_string(points.width) + "x" +
                              std::to_string(points.height));
    }
    const std::size_t n = neutral.vertex_count();
    FAP_REQUIRE(neutral.parts.size() == n && neutral.normals.size() == 3 * n,
                "mesh needs one part and one normal per vertex");

    // Model coordinates are scaled to about unit size so the TPS system is well conditioned.
    float min_x = 1e30f, max_x = -1e30f;
    for (std::size_t v = 0; v < n; ++v) {
        min_x = std::min(min_x, neutral.positions[3 * v]);
        max_x = std::max(max_x, neutral.positions[3 * v]);
    }
    const double scale = max_x > min_x ? 1.0 / (max_x - min_x) : 1.0;
    auto model_xy = [&](std::size_t v) {
        return Eigen::Vector2d(neutral.positions[3 * v] * scale,
                               neutral.positions[3 * v + 1] * scale);
    };

    std::vector<Eigen::Vector2d> from, to;
    std::vector<cv::Point2f> hull_in;
    bool pupils = true, corners = true;
    for (const auto& info : fap::feature_points()) {
        const auto idx = fap::feature_point_index(info.id);
        const std::int32_t vert = idx ? neutral.feature_vertex[static_cast<std::size_t>(*idx)] : -1;
        const auto photo = points.points.get(info.id);
        const bool have = vert >= 0 && static_cast<std::size_t>(vert) < n && photo.has_value();
        const std::string s = info.id.str();
        if (!have && (s == "3.5" || s == "3.6")) {
            pupils = false;
        }
        if (!have && (s == "8.3" || s == "8.4")) {
            corners = false;
        }
        if (!have) {
            continue;
        }
        const Eigen::Vector2d m = model_xy(static_cast<std::size_t>(vert));
        from.push_back(m);
        to.emplace_back(photo->x, photo->y);
        hull_in.emplace_back(static_cast<float>(m.x()), static_cast<float>(m.y()));
    }
    if (from.size() < 6 || !pupils || !corners) {
        throw fap::InputError(
                "clone texture: need at least 6 feature points on both the mesh and the photo, "
                "including 3.5, 3.6, 8.3 and 8.4; matched " +
                std::to_string(from.size()));
    }
    const ThinPlateSpline warp(from, to, 1e-4);

    std::vector<cv::Point2f> hull;
    cv::convexHull(hull_in, hull);
    // The FP hull ends at the brows and chin; the textured region reaches a little beyond it.
    const auto [lo, hi] = std::minmax_element(
            hull.begin(), hull.end(), [](const auto& a, const auto& b) { return a.y < b.y; });
    const double feather = 0.12 * static_cast<double>(hi->y - lo->y);

    CloneTexture out;
    out.image = photo_bgr.clone();  // clone() is continuous
    out.uvs.resize(2 * n);
    out.weights.assign(n, 0.f);
    out.matched_points = static_cast<int>(from.size());
    std::vector<cv::Vec3b> samples;
    const std::vector<float>& normals = neutral.normals;
    const double w_px = photo_bgr.cols, h_px = photo_bgr.rows;
    for (std::size_t v = 0; v < n; ++v) {
        const Eigen::Vector2d m = model_xy(v);
        const Eigen::Vector2d p = warp(m);
        out.uvs[2 * v] = static_cast<float>(p.x() / w_px);
        out.uvs[2 * v + 1] = static_cast<float>(p.y() / h_px);
        if (!textured_part(neutral.parts[v])) {
            continue;
        }
        const double inside = cv::pointPolygonTest(
                hull, cv::Point2f(static_cast<float>(m.x()), static_cast<float>(m.y())), true);
        const double region = smoothstep(-feather, 0.3 * feather, inside);
        const double facing = smoothstep(0.25, 0.6, normals[3 * v + 2]);
        const bool in_photo = p.x() >= 0 && p.y() >= 0 && p.x() < w_px && p.y() < h_px;
        const double w = in_photo ? region * facing : 0.0;
        out.weights[v] = static_cast<float>(w);
        if (w > 0.95 && neutral.parts[v] == Part::Skin) {
            samples.push_back(
                    photo_bgr.at<cv::Vec3b>(static_cast<int>(p.y()), static_cast<int>(p.x())));
        }
    }
    if (!samples.empty()) {
        for (int c = 0; c < 3; ++c) {
            std::vector<int> ch;
            ch.reserve(samples.size());
            for (const auto& s : samples) {
                ch.push_back(s[c]);
            }
            std::nth_element(ch.begin(), ch.begin() + static_cast<std::ptrdiff_t>(ch.size() / 2),
                             ch.end());
            out.skin_rgb[static_cast<std::size_t>(2 - c)] =
                    static_cast<float>(ch[ch.size() / 2]) / 255.f;
        }
    } else {
        out.skin_rgb = default_look().parts[static_cast<std::size_t>(Part::Skin)].color;
    }
    return out;
}

void apply_skin_tone(Look& look, const std::array<float, 3>& skin_rgb) {
    for (Part p : {Part::Skin, Part::UpperLeftLid, Part::LowerLeftLid, Part::UpperRightLid,
                   Part::LowerRightLid}) {
        look.parts[static_cast<std::size_t>(p)].color = skin_rgb;
    }
}

}  // namespace player
