// SPDX-License-Identifier: MIT
// eval_robustness scores fapcast's own tracker.
#include "tracker_under_test.hpp"

namespace tracker::test {

namespace {

class Fapcast final : public TrackerUnderTest {
public:
    Fapcast(const InitBoxes& boxes, const cv::Mat& frame0) : tracker_(boxes, frame0) {}
    TrackResult track(const cv::Mat& gray) override { return tracker_.track(gray); }

private:
    FaceTracker tracker_;
};

}  // namespace

std::string tracker_under_test_name() { return "fapcast"; }

std::unique_ptr<TrackerUnderTest> make_tracker_under_test(
        const cv::Mat& frame0, const std::function<InitBoxes()>& init_boxes) {
    return std::make_unique<Fapcast>(init_boxes(), frame0);
}

}  // namespace tracker::test
