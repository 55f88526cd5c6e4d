// SPDX-License-Identifier: MIT
// The face tracker eval_robustness scores, behind one interface: fapcast's FaceTracker
// (tracker_under_test_fapcast.cpp, tool eval_robustness) or a comparison model
// (tracker_under_test_dlib.cpp, tool eval_robustness_dlib, built only when dlib is found).
#pragma once

#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "tracker/face_tracker.hpp"

namespace tracker::test {

class TrackerUnderTest {
public:
    virtual ~TrackerUnderTest() = default;
    /// The next CV_8UC1 frame: the state and the points it places (nullopt = undefined).
    virtual TrackResult track(const cv::Mat& gray) = 0;
};

/// "fapcast" or "dlib 68", for the tables and the JSON.
[[nodiscard]] std::string tracker_under_test_name();

/// Starts one on frame 0. `init_boxes` gives the boxes (from the GT or auto_init; it throws
/// when there are none); a model that needs no boxes does not call it. Throws std::exception
/// with the reason when it cannot start.
[[nodiscard]] std::unique_ptr<TrackerUnderTest> make_tracker_under_test(
        const cv::Mat& frame0, const std::function<InitBoxes()>& init_boxes);

}  // namespace tracker::test
