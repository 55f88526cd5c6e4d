// SPDX-License-Identifier: MIT
// track.csv formatting; column names follow the MPEG-4 ids so tools can find points by name.
#include "track_csv.hpp"

#include <cstdio>

namespace tracker::app {

const std::array<TrackedPoint, kNumCsvPoints>& csv_points() {
    using P = TrackedPoint;
    static const std::array<TrackedPoint, kNumCsvPoints> kPoints{
            P::LeftPupil,      P::RightPupil,      P::LeftUpperLid,  P::RightUpperLid,
            P::LeftLowerLid,   P::RightLowerLid,   P::LeftBrowInner, P::RightBrowInner,
            P::LeftBrowMiddle, P::RightBrowMiddle, P::LeftBrowOuter, P::RightBrowOuter,
            P::UpperLipOuter,  P::LowerLipOuter,   P::LeftLipCorner, P::RightLipCorner,
            P::UpperLipInner,  P::LowerLipInner,   P::NoseBase};
    return kPoints;
}

std::string track_csv_header() {
    std::string h = "frame,state,confidence";
    for (const TrackedPoint p : csv_points()) {
        const fap::FeaturePointId id = feature_point_of(p);
        const std::string name = "fp" + std::to_string(id.group) + "_" + std::to_string(id.index);
        h += "," + name + "_x," + name + "_y";
    }
    // The head pose (FAPs 48-50, degrees, smoothed), its state, what is not followed, and the
    // fit's rms error (px).
    h += ",yaw,pitch,roll,pose,pose_hidden,pose_rms_px";
    // The eye corners the pose is fitted to, and each eye's rotation in the head (degrees, the
    // signs of FAPs 23-26).
    for (int c = 0; c < kNumEyeCorners; ++c) {
        const fap::FeaturePointId id = feature_point_of(static_cast<EyeCorner>(c));
        const std::string name = "fp" + std::to_string(id.group) + "_" + std::to_string(id.index);
        h += "," + name + "_x," + name + "_y";
    }
    h += ",fp9_3_x,fp9_3_y,gaze_left_yaw,gaze_left_pitch,gaze_right_yaw,gaze_right_pitch";
    return h;
}

namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

void append_pose(std::string& row, const HeadPose& hp) {
    if (hp.state == HeadPoseState::None) {
        row += ",,,,none,,";
        return;
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, ",%.2f,%.2f,%.2f,", hp.smooth_yaw_rad * kDeg,
                  hp.smooth_pitch_rad * kDeg, hp.smooth_roll_rad * kDeg);
    row += buf;
    row += to_string(hp.state);
    std::string hidden;
    for (const auto& [on, what] :
         {std::pair{hp.left_hidden, "left"}, std::pair{hp.right_hidden, "right"},
          std::pair{hp.eyes_covered, "eyes"}}) {
        if (on) {
            hidden += hidden.empty() ? what : std::string("+") + what;
        }
    }
    row += "," + hidden;
    std::snprintf(buf, sizeof buf, ",%.2f", static_cast<double>(hp.residual_px));
    row += buf;
}

}  // namespace

std::string track_csv_row(std::uint32_t frame, const TrackResult& r) {
    std::string row = std::to_string(frame) + "," + std::string(to_string(r.state)) + ",";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3f", static_cast<double>(r.confidence));
    row += buf;
    for (const TrackedPoint p : csv_points()) {
        const auto& pt = r.point(p);
        if (pt) {
            std::snprintf(buf, sizeof buf, ",%.2f,%.2f", static_cast<double>(pt->x),
                          static_cast<double>(pt->y));
            row += buf;
        } else {
            row += ",,";
        }
    }
    append_pose(row, r.head_pose);
    for (const auto& c : r.eye_corners) {
        if (c) {
            std::snprintf(buf, sizeof buf, ",%.2f,%.2f", static_cast<double>(c->x),
                          static_cast<double>(c->y));
            row += buf;
        } else {
            row += ",,";
        }
    }
    if (r.nose_tip) {
        std::snprintf(buf, sizeof buf, ",%.2f,%.2f", static_cast<double>(r.nose_tip->x),
                      static_cast<double>(r.nose_tip->y));
        row += buf;
    } else {
        row += ",,";
    }
    for (const auto& g : r.gaze_rad) {
        if (g) {
            std::snprintf(buf, sizeof buf, ",%.2f,%.2f", g->x * kDeg, g->y * kDeg);
            row += buf;
        } else {
            row += ",,";
        }
    }
    return row;
}

TrackCsvWriter::TrackCsvWriter(const std::filesystem::path& path) : file_(path) {
    file_.stream() << track_csv_header() << '\n';
}

void TrackCsvWriter::write(std::uint32_t frame, const TrackResult& r) {
    file_.stream() << track_csv_row(frame, r) << '\n';
}

void TrackCsvWriter::finish() { file_.finish(); }

void TrackCsvWriter::commit() { file_.commit(); }

}  // namespace tracker::app
