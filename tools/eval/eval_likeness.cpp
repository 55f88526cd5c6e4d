// SPDX-License-Identifier: MIT
// eval_likeness: how much a rendered face looks like a photo of the person, measured with an
// independent landmark model (dlib's 68 points, Debian libdlib-data; for measuring only):
//   shape = median landmark residual after a similarity fit of the image onto the photo, in the
//           photo's inter-ocular distances (eye centres);
//   appearance = normalised cross-correlation of the gray inner face (the jaw line up to the
//           brows) after warping the image onto the photo with that fit.
// Usage: eval_likeness PHOTO IMAGE [--max-shape X] [--min-ncc Y] [--overlay OUT.png]
// Prints one JSON object; exit 3 when a --max/--min bound is missed, 1 when no face is found.

#include <CLI/CLI.hpp>
#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dlib_landmarks.hpp"

namespace {

using fap::eval::Landmarks;
using fap::eval::mean_of;

/// Least-squares similarity (rotation, scale, shift) taking `from` onto `to`, as a 2x3 matrix.
cv::Mat similarity(const Landmarks& from, const Landmarks& to) {
    Eigen::MatrixXd a(2 * 68, 4);
    Eigen::VectorXd b(2 * 68);
    for (int k = 0; k < 68; ++k) {
        const auto& p = from[static_cast<std::size_t>(k)];
        a.row(2 * k) << p.x, -p.y, 1, 0;
        a.row(2 * k + 1) << p.y, p.x, 0, 1;
        b(2 * k) = to[static_cast<std::size_t>(k)].x;
        b(2 * k + 1) = to[static_cast<std::size_t>(k)].y;
    }
    const Eigen::Vector4d s = a.colPivHouseholderQr().solve(b);
    return (cv::Mat_<double>(2, 3) << s(0), -s(1), s(2), s(1), s(0), s(3));
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
            "eval_likeness: dlib-landmark shape residual and inner-face NCC of IMAGE against "
            "PHOTO"};
    std::string photo_path, image_path, overlay_path;
    double max_shape = -1, min_ncc = -2;
    app.add_option("photo", photo_path, "The person's photo (the reference)")
            ->required()
            ->check(CLI::ExistingFile);
    app.add_option("image", image_path, "The rendered (or other) face to compare")
            ->required()
            ->check(CLI::ExistingFile);
    app.add_option("--max-shape", max_shape,
                   "Fail (exit 3) when the shape residual exceeds this (IOD)");
    app.add_option("--min-ncc", min_ncc, "Fail (exit 3) when the inner-face NCC is below this");
    app.add_option("--overlay", overlay_path,
                   "Write the image warped onto the photo, landmarks drawn");
    CLI11_PARSE(app, argc, argv);

    const cv::Mat photo = cv::imread(photo_path, cv::IMREAD_COLOR);
    const cv::Mat image = cv::imread(image_path, cv::IMREAD_COLOR);
    for (const auto& [m, path] : {std::pair{&photo, photo_path}, std::pair{&image, image_path}}) {
        if (m->empty()) {
            std::cerr << "eval_likeness: error: cannot read '" << path << "' as an image\n";
            return 2;
        }
    }
    const auto gray_landmarks = [](const cv::Mat& bgr) {
        cv::Mat gray;
        cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
        return fap::eval::find_landmarks(gray);
    };
    const auto lp = gray_landmarks(photo);
    const auto li = gray_landmarks(image);
    if (!lp || !li) {
        std::cerr << "eval_likeness: error: no face found in '" << (lp ? image_path : photo_path)
                  << "'\n";
        return 1;
    }
    const cv::Mat fit = similarity(*li, *lp);
    const double iod = cv::norm(mean_of(*lp, 36, 41) - mean_of(*lp, 42, 47));
    std::vector<double> residual;
    Landmarks mapped;
    for (std::size_t k = 0; k < 68; ++k) {
        const cv::Point2d p = (*li)[k];
        mapped[k] = cv::Point2d(
                fit.at<double>(0, 0) * p.x + fit.at<double>(0, 1) * p.y + fit.at<double>(0, 2),
                fit.at<double>(1, 0) * p.x + fit.at<double>(1, 1) * p.y + fit.at<double>(1, 2));
        residual.push_back(cv::norm(mapped[k] - (*lp)[k]) / iod);
    }
    std::nth_element(residual.begin(), residual.begin() + 34, residual.end());
    const double shape = residual[34];

    // The inner face: the jaw line (0-16) closed over the brows (26 back to 17).
    std::vector<cv::Point> inner;
    for (std::size_t k = 0; k <= 16; ++k) {
        inner.emplace_back(cv::Point((*lp)[k]));
    }
    for (std::size_t k = 26; k >= 17; --k) {
        inner.emplace_back(cv::Point((*lp)[k]));
    }
    cv::Mat mask = cv::Mat::zeros(photo.size(), CV_8U);
    cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{inner}, cv::Scalar(255));
    cv::Mat warped, gray_p, gray_w;
    cv::warpAffine(image, warped, fit, photo.size(), cv::INTER_AREA, cv::BORDER_CONSTANT);
    cv::cvtColor(photo, gray_p, cv::COLOR_BGR2GRAY);
    cv::cvtColor(warped, gray_w, cv::COLOR_BGR2GRAY);
    gray_p.convertTo(gray_p, CV_64F);
    gray_w.convertTo(gray_w, CV_64F);
    const cv::Scalar mp = cv::mean(gray_p, mask), mw = cv::mean(gray_w, mask);
    const cv::Mat dp = gray_p - mp[0], dw = gray_w - mw[0];
    cv::Mat m64;
    mask.convertTo(m64, CV_64F, 1.0 / 255);
    const double sp = cv::sum(dp.mul(dp).mul(m64))[0], sw = cv::sum(dw.mul(dw).mul(m64))[0];
    const double ncc = cv::sum(dp.mul(dw).mul(m64))[0] / std::sqrt(sp * sw);

    if (!overlay_path.empty()) {
        cv::Mat ov = warped.clone();
        for (std::size_t k = 0; k < 68; ++k) {
            cv::circle(ov, cv::Point((*lp)[k]), 1, cv::Scalar(0, 255, 0), cv::FILLED);
            cv::circle(ov, cv::Point(mapped[k]), 1, cv::Scalar(0, 0, 255), cv::FILLED);
        }
        cv::polylines(ov, inner, true, cv::Scalar(255, 255, 0));
        cv::imwrite(overlay_path, ov);
    }
    nlohmann::ordered_json j;
    j["photo"] = photo_path;
    j["image"] = image_path;
    j["shape_residual_iod"] = shape;
    j["inner_face_ncc"] = ncc;
    j["photo_iod_px"] = iod;
    std::cout << j.dump() << "\n";
    const bool missed = (max_shape >= 0 && shape > max_shape) || (min_ncc > -2 && ncc < min_ncc);
    return missed ? 3 : 0;
}
