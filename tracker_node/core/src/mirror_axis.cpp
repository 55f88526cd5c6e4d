// SPDX-License-Identifier: MIT
// A face band's mirror axis (see mirror_axis.hpp).
#include "mirror_axis.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace tracker::detail {

MirrorAxis mirror_axis(const cv::Mat& gray, cv::Point2f origin, cv::Point2f u, cv::Point2f v,
                       float d, const MirrorBand& band) {
    const float s = band.scale;
    const int w = static_cast<int>(2 * band.half_width * s);
    const int h = static_cast<int>((band.bottom - band.top) * s);
    const int max_off = static_cast<int>(band.max_offset * s);
    const int reach = band.reach > 0 ? static_cast<int>(band.reach * s) : w / 2 - max_off - 1;
    if (w <= 0 || h <= 0 || reach < 1 || w / 2 + max_off + reach >= w ||
        w / 2 - max_off - reach < 0) {
        return {};
    }
    // Canonical (x, y) -> image: origin + d * ((x / s - half_width) u + (y / s + top) v).
    const float k = d / s;
    const cv::Point2f o = origin + d * (-band.half_width * u + band.top * v);
    const cv::Matx23f to_image(k * u.x, k * v.x, o.x, k * u.y, k * v.y, o.y);
    cv::Mat img;
    cv::warpAffine(gray, img, to_image, {w, h}, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REPLICATE);
    img.convertTo(img, CV_32F);
    cv::GaussianBlur(img, img, {0, 0}, band.blur);
    // Each gradient with the sign its mirror image takes: the horizontal one changes sign.
    struct Gradient {
        cv::Mat g;
        float mirrored;
    };
    std::vector<Gradient> grads(band.both_gradients ? 2 : 1);
    cv::Sobel(img, grads[0].g, CV_32F, 0, 1);
    grads[0].mirrored = 1;
    if (band.both_gradients) {
        cv::Sobel(img, grads[1].g, CV_32F, 1, 0);
        grads[1].mirrored = -1;
    }
    std::vector<float> cost;
    for (int off = -max_off; off <= max_off; ++off) {
        const int axis = w / 2 + off;
        double diff = 0, energy = 1e-6;
        for (int y = 0; y < h; ++y) {
            for (const Gradient& grad : grads) {
                const float* row = grad.g.ptr<float>(y);
                for (int dx = 1; dx <= reach; ++dx) {
                    const float a = row[axis - dx], b = grad.mirrored * row[axis + dx];
                    diff += (a - b) * (a - b);
                    energy += a * a + b * b;
                }
            }
        }
        cost.push_back(static_cast<float>(diff / energy));
    }
    const auto best = static_cast<int>(std::min_element(cost.begin(), cost.end()) - cost.begin());
    const int last = static_cast<int>(cost.size()) - 1;
    double at = best;
    if (band.subpixel && best > 0 && best < last) {
        const double a = cost[static_cast<std::size_t>(best - 1)];
        const double b = cost[static_cast<std::size_t>(best)];
        const double c = cost[static_cast<std::size_t>(best + 1)];
        const double curve = a - 2 * b + c;
        if (curve > 0) {
            at += 0.5 * (a - c) / curve;
        }
    }
    return {static_cast<float>((at - max_off) / s), best > 0 && best < last};
}

}  // namespace tracker::detail
