// SPDX-License-Identifier: MIT
#include "dlib_landmarks.hpp"

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace fap::eval {

std::optional<Landmarks> find_landmarks(const cv::Mat& gray) {
    static dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
    static const dlib::shape_predictor predictor = [] {
        dlib::shape_predictor sp;
        dlib::deserialize(DLIB_68_MODEL) >> sp;
        return sp;
    }();
    const double up = gray.cols < 480 ? 2.0 : 1.0;
    cv::Mat big;
    if (up != 1.0) {
        cv::resize(gray, big, cv::Size(), up, up, cv::INTER_CUBIC);
    } else {
        big = gray;
    }
    const dlib::cv_image<uchar> img(big);
    const auto faces = detector(img);
    if (faces.empty()) {
        return std::nullopt;
    }
    const auto largest =
            *std::max_element(faces.begin(), faces.end(),
                              [](const auto& a, const auto& b) { return a.area() < b.area(); });
    const dlib::full_object_detection shape = predictor(img, largest);
    Landmarks out;
    for (unsigned long k = 0; k < 68; ++k) {
        out[k] = cv::Point2d(static_cast<double>(shape.part(k).x()) / up,
                             static_cast<double>(shape.part(k).y()) / up);
    }
    return out;
}

cv::Point2d mean_of(const Landmarks& l, std::size_t from, std::size_t to) {
    cv::Point2d s(0, 0);
    for (std::size_t k = from; k <= to; ++k) {
        s += l[k];
    }
    return s / static_cast<double>(to - from + 1);
}

}  // namespace fap::eval
