// SPDX-License-Identifier: MIT
// eval_robustness_dlib scores dlib's 68-point model (Debian libdlib-data) on the same degraded
// frames, for comparison only: the HOG face detector, then the shape predictor, every frame.
#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>

#include <opencv2/imgproc.hpp>
#include <optional>

#include "tracker_under_test.hpp"

namespace tracker::test {

namespace {

constexpr double kDetectFaceWidth = 100;  // px: dlib's detector finds faces from 80 px wide

const dlib::shape_predictor& predictor() {
    static const dlib::shape_predictor kPredictor = [] {
        dlib::shape_predictor sp;
        dlib::deserialize(DLIB_68_MODEL) >> sp;
        return sp;
    }();
    return kPredictor;
}

/// dlib (iBUG 300-W) indices of each tracked point; several are averaged. Image left = the
/// subject's right: the subject's left eye is 42-47, the left brow 22-26, the left corner 54.
const std::vector<std::vector<unsigned long>>& ibug_points() {
    static const std::vector<std::vector<unsigned long>> kPoints{
            {42, 43, 44, 45, 46, 47},  // 3.5 left pupil: eye centre
            {36, 37, 38, 39, 40, 41},  // 3.6
            {43, 44},                  // 3.1 left upper lid
            {37, 38},                  // 3.2
            {46, 47},                  // 3.3 left lower lid
            {40, 41},                  // 3.4
            {22},                      // 4.1 left brow inner
            {21},                      // 4.2
            {24},                      // 4.3 left brow middle
            {19},                      // 4.4
            {26},                      // 4.5 left brow outer
            {17},                      // 4.6
            {51},                      // 8.1 upper outer lip
            {57},                      // 8.2 lower outer lip
            {54},                      // 8.3 left corner
            {48},                      // 8.4
            {62},                      // 2.2 upper inner lip
            {66},                      // 2.3 lower inner lip
            {33},                      // 9.15 nose base
            {8},                       // 2.1 chin
    };
    return kPoints;
}

class Dlib68 final : public TrackerUnderTest {
public:
    Dlib68() : detector_(dlib::get_frontal_face_detector()) { (void)predictor(); }

    TrackResult track(const cv::Mat& gray) override {
        TrackResult r;
        r.frame_index = frame_++;
        last_ = detect(gray);
        if (!last_) {
            r.state = TrackState::Lost;
            return r;
        }
        const dlib::full_object_detection shape = predictor()(dlib::cv_image<uchar>(gray), *last_);
        for (std::size_t i = 0; i < ibug_points().size(); ++i) {
            cv::Point2f sum(0, 0);
            for (const unsigned long k : ibug_points()[i]) {
                sum += cv::Point2f(static_cast<float>(shape.part(k).x()),
                                   static_cast<float>(shape.part(k).y()));
            }
            r.points[i] = sum / static_cast<float>(ibug_points()[i].size());
        }
        r.state = TrackState::Tracking;
        return r;
    }

private:
    /// The face near the last one (its surroundings scaled to a 100 px face), else anywhere in
    /// the frame scaled so a 2/3-size face is found too; the largest when there are several.
    std::optional<dlib::rectangle> detect(const cv::Mat& gray) {
        if (last_) {
            const double w = static_cast<double>(last_->width());
            const cv::Rect near =
                    cv::Rect(static_cast<int>(static_cast<double>(last_->left()) - 0.7 * w),
                             static_cast<int>(static_cast<double>(last_->top()) - 0.7 * w),
                             static_cast<int>(2.4 * w), static_cast<int>(2.4 * w)) &
                    cv::Rect(0, 0, gray.cols, gray.rows);
            if (auto face = detect_in(gray, near, kDetectFaceWidth / w)) {
                return face;
            }
        }
        return detect_in(gray, cv::Rect(0, 0, gray.cols, gray.rows), 480.0 / gray.cols);
    }

    std::optional<dlib::rectangle> detect_in(const cv::Mat& gray, const cv::Rect& roi,
                                             double scale) {
        cv::resize(gray(roi), scaled_, cv::Size(), scale, scale,
                   scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
        const std::vector<dlib::rectangle> faces = detector_(dlib::cv_image<uchar>(scaled_));
        if (faces.empty()) {
            return std::nullopt;
        }
        const dlib::rectangle& f = *std::max_element(
                faces.begin(), faces.end(), [](const dlib::rectangle& a, const dlib::rectangle& b) {
                    return a.area() < b.area();
                });
        const auto back = [&](long v, int offset) {
            return static_cast<long>(std::lround(static_cast<double>(v) / scale)) + offset;
        };
        return dlib::rectangle(back(f.left(), roi.x), back(f.top(), roi.y), back(f.right(), roi.x),
                               back(f.bottom(), roi.y));
    }

    dlib::frontal_face_detector detector_;
    std::optional<dlib::rectangle> last_;
    cv::Mat scaled_;
    std::uint32_t frame_ = 0;
};

}  // namespace

std::string tracker_under_test_name() { return "dlib 68"; }

std::unique_ptr<TrackerUnderTest> make_tracker_under_test(const cv::Mat& /*frame0*/,
                                                          const std::function<InitBoxes()>&) {
    return std::make_unique<Dlib68>();
}

}  // namespace tracker::test
