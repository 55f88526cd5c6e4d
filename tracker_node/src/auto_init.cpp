// SPDX-License-Identifier: MIT
// auto_init: Haar face + eye cascades (Debian opencv-data) and face proportions -> init boxes.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "fap/error.hpp"
#include "tracker/init_boxes.hpp"
#include "tracker/stages.hpp"

namespace tracker {
namespace {

std::filesystem::path cascade_root(const std::filesystem::path& dir) {
    if (!dir.empty()) {
        return dir;
    }
    if (const char* env = std::getenv("FAP_HAAR_DIR"); env != nullptr && *env != '\0') {
        return env;
    }
    return "/usr/share/opencv4/haarcascades";
}

cv::CascadeClassifier load_cascade(const std::filesystem::path& file) {
    cv::CascadeClassifier c;
    if (!std::filesystem::exists(file) || !c.load(file.string())) {
        throw fap::InputError("auto_init: cannot load Haar cascade '" + file.string() +
                              "' (install Debian package opencv-data, or set FAP_HAAR_DIR)");
    }
    return c;
}

cv::Rect box_at(cv::Point2f c, float w, float h) {
    return {static_cast<int>(std::lround(c.x - 0.5f * w)),
            static_cast<int>(std::lround(c.y - 0.5f * h)),
            std::max(2, static_cast<int>(std::lround(w))),
            std::max(2, static_cast<int>(std::lround(h)))};
}

}  // namespace

std::optional<InitBoxes> auto_init(const cv::Mat& gray, const std::filesystem::path& cascade_dir) {
    if (gray.empty() || gray.type() != CV_8UC1) {
        throw fap::InputError("auto_init: expected a non-empty CV_8UC1 image");
    }
    const auto root = cascade_root(cascade_dir);
    cv::CascadeClassifier face_c = load_cascade(root / "haarcascade_frontalface_alt2.xml");
    cv::CascadeClassifier eye_c = load_cascade(root / "haarcascade_eye.xml");

    cv::Mat eq;
    cv::equalizeHist(gray, eq);
    std::vector<cv::Rect> faces;
    const int min_face = std::max(24, std::min(gray.cols, gray.rows) / 6);
    face_c.detectMultiScale(eq, faces, 1.1, 3, 0, cv::Size(min_face, min_face));
    if (faces.empty()) {
        return std::nullopt;
    }
    const cv::Rect face = *std::max_element(
            faces.begin(), faces.end(),
            [](const cv::Rect& a, const cv::Rect& b) { return a.area() < b.area(); });
    const auto fw = static_cast<float>(face.width);
    const auto fh = static_cast<float>(face.height);
    // Face proportions of the frontal cascade's box: pupils at 30 % / 70 % across, 38 % down.
    cv::Point2f eye_r(static_cast<float>(face.x) + 0.31f * fw,
                      static_cast<float>(face.y) + 0.38f * fh);
    cv::Point2f eye_l(static_cast<float>(face.x) + 0.69f * fw,
                      static_cast<float>(face.y) + 0.38f * fh);
    std::vector<cv::Rect> eyes;
    const cv::Rect upper(face.x, face.y + face.height / 5, face.width, face.height * 2 / 5);
    eye_c.detectMultiScale(eq(upper), eyes, 1.1, 3, 0, cv::Size(face.width / 8, face.width / 8));
    for (const cv::Rect& e : eyes) {
        const cv::Point2f c(
                static_cast<float>(upper.x + e.x) + 0.5f * static_cast<float>(e.width),
                static_cast<float>(upper.y + e.y) + 0.5f * static_cast<float>(e.height));
        // Use a detection only if it agrees with the proportions (the cascade also fires on brows).
        if (std::hypot(c.x - eye_r.x, c.y - eye_r.y) < 0.12f * fw) {
            eye_r = c;
        } else if (std::hypot(c.x - eye_l.x, c.y - eye_l.y) < 0.12f * fw) {
            eye_l = c;
        }
    }
    // Refine each eye to the darkest round blob (the iris) with the pupil energy.
    float d = std::hypot(eye_l.x - eye_r.x, eye_l.y - eye_r.y);
    PupilModel m;
    m.radius = std::max(2.0f, 0.095f * d);
    const int search = std::max(3, static_cast<int>(std::lround(0.12f * d)));
    eye_r = find_pupil(gray, eye_r, search, m).center;
    eye_l = find_pupil(gray, eye_l, search, m).center;
    d = std::hypot(eye_l.x - eye_r.x, eye_l.y - eye_r.y);
    if (d < 0.25f * fw || d > 0.7f * fw) {
        return std::nullopt;
    }
    // Everything else in eye-line coordinates (u along the eyes, v down), in units of d.
    const cv::Point2f mid = 0.5f * (eye_l + eye_r);
    const cv::Point2f u = (eye_l - eye_r) / d;
    const cv::Point2f v(-u.y, u.x);
    const auto at = [&](float du, float dv) { return mid + d * (du * u + dv * v); };
    InitBoxes b;
    const float pupil_box = 0.2f * d;
    b.left_pupil = box_at(eye_l, pupil_box, pupil_box);
    b.right_pupil = box_at(eye_r, pupil_box, pupil_box);
    b.left_brow = box_at(at(0.5f, -0.38f), 0.2f * d, 0.14f * d);
    b.right_brow = box_at(at(-0.5f, -0.38f), 0.2f * d, 0.14f * d);
    b.nose = box_at(at(0.0f, 0.55f), 0.5f * d, 0.4f * d);
    b.mouth = box_at(at(0.0f, 1.17f), 1.05f * d, 0.6f * d);
    split_mouth_box(b);
    try {
        validate_init_boxes(b, gray.size());
    } catch (const fap::InputError&) {
        return std::nullopt;  // the face touches the border: not a usable initial frame
    }
    return b;
}

}  // namespace tracker
