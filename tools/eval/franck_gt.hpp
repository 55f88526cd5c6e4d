// SPDX-License-Identifier: MIT
// Test helpers: the FG-NET franck ground truth (68 points per frame), GT-derived init boxes,
// errors.
#pragma once

#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "tracker/face_tracker.hpp"

namespace tracker::test {

/// franck_gt68_webm360.txt: one row per frame, 68 points in webm pixels. Empty if unreadable.
inline std::vector<std::vector<cv::Point2f>> load_franck_gt(const std::string& path) {
    std::vector<std::vector<cv::Point2f>> gt;
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') {
            continue;
        }
        std::istringstream is(line);
        int frame = 0;
        is >> frame;
        std::vector<cv::Point2f> pts(68);
        for (auto& p : pts) {
            is >> p.x >> p.y;
        }
        if (!is || frame != static_cast<int>(gt.size())) {
            return {};
        }
        gt.push_back(std::move(pts));
    }
    return gt;
}

inline cv::Rect box_around(cv::Point2f c, float w, float h) {
    return {static_cast<int>(std::lround(c.x - 0.5f * w)),
            static_cast<int>(std::lround(c.y - 0.5f * h)), static_cast<int>(std::lround(w)),
            static_cast<int>(std::lround(h))};
}

/// Init boxes as a user would place them on frame `g` (pupil boxes on the pupils, brow boxes on the
/// brow centres, nose box on the nostrils, mouth box from corner to corner, nose base to chin top).
inline InitBoxes boxes_from_gt(const std::vector<cv::Point2f>& g) {
    const float iod = static_cast<float>(cv::norm(g[31] - g[36]));
    InitBoxes b;
    b.left_pupil = box_around(g[36], 0.2f * iod, 0.2f * iod);
    b.right_pupil = box_around(g[31], 0.2f * iod, 0.2f * iod);
    const auto mean = [&](std::initializer_list<int> ids) {
        cv::Point2f s(0, 0);
        for (int i : ids) {
            s += g[static_cast<std::size_t>(i)];
        }
        return s / static_cast<float>(ids.size());
    };
    b.left_brow = box_around(mean({16, 17, 19, 20}), 0.2f * iod, 0.14f * iod);
    b.right_brow = box_around(mean({22, 23, 25, 26}), 0.2f * iod, 0.14f * iod);
    b.nose = box_around(mean({40, 41, 42, 46, 47}) - cv::Point2f(0, 0.05f * iod), 0.5f * iod,
                        0.35f * iod);
    const float x0 = g[48].x - 0.12f * iod;
    const float x1 = g[54].x + 0.12f * iod;
    const float y0 = g[41].y + 0.03f * iod;
    const float y1 = g[57].y + 0.2f * iod;
    b.mouth = cv::Rect(static_cast<int>(std::lround(x0)), static_cast<int>(std::lround(y0)),
                       static_cast<int>(std::lround(x1 - x0)),
                       static_cast<int>(std::lround(y1 - y0)));
    split_mouth_box(b);
    return b;
}

/// GT point (FG-NET index) for a tracked point, or nullopt when the GT has no counterpart.
inline std::optional<cv::Point2f> gt_point(const std::vector<cv::Point2f>& g, TrackedPoint p) {
    switch (p) {
        case TrackedPoint::LeftPupil:
            return g[36];
        case TrackedPoint::RightPupil:
            return g[31];
        case TrackedPoint::LeftUpperLid:
            return g[33];
        case TrackedPoint::RightUpperLid:
            return g[28];
        case TrackedPoint::LeftLowerLid:
            return g[35];
        case TrackedPoint::RightLowerLid:
            return g[30];
        case TrackedPoint::LeftBrowInner:
            return g[18];
        case TrackedPoint::RightBrowInner:
            return g[24];
        case TrackedPoint::LeftBrowMiddle:
            return 0.25f * (g[16] + g[17] + g[19] + g[20]);
        case TrackedPoint::RightBrowMiddle:
            return 0.25f * (g[22] + g[23] + g[25] + g[26]);
        case TrackedPoint::LeftBrowOuter:
            return g[15];
        case TrackedPoint::RightBrowOuter:
            return g[21];
        case TrackedPoint::UpperLipOuter:
            return g[51];
        case TrackedPoint::LowerLipOuter:
            return g[57];
        case TrackedPoint::LeftLipCorner:
            return g[54];
        case TrackedPoint::RightLipCorner:
            return g[48];
        case TrackedPoint::UpperLipInner:
            return g[64];
        case TrackedPoint::LowerLipInner:
            return g[61];
        case TrackedPoint::NoseBase:
            return g[41];
        case TrackedPoint::Chin:
            return g[7];
    }
    return std::nullopt;
}

}  // namespace tracker::test
