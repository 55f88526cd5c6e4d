// SPDX-License-Identifier: MIT
// compare_dlib: a tracker's points (tracker_node --track-out CSV) against dlib's 68 landmarks on
// the same frames (dlib_points' rows, iBUG numbering): per frame the pupils against dlib's eye
// centres, the lip corners against 48 / 54 and the inner-lip gap against 62-66, in dlib's
// inter-ocular distances; medians, p90s and the share of frames with both pupils defined. An
// agreement, not an accuracy: dlib is itself about 0.04 IOD off on franck's pupils. For clips
// without ground truth (another person, another room), comparison only.
// Usage: compare_dlib TRACK.csv DLIB_POINTS.txt [--frames A-B] [--json OUT.json]
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/program/run_main.hpp"
#include "pose_reference_core.hpp"
#include "track_csv.hpp"

namespace {

using fap::tools::quantile;

cv::Point2d as_point(const fap::tools::Pt& p) { return {p.x, p.y}; }

int compare(int argc, char** argv) {
    CLI::App app{
            "compare_dlib: a tracker's pupils, lip corners and inner-lip gap (tracker_node "
            "--track-out) against dlib's 68 points (dlib_points) per frame, in dlib's IODs"};
    std::string track_path, dlib_path, range_text, json_path;
    app.add_option("track", track_path, "tracker_node --track-out CSV")->required();
    app.add_option("dlib", dlib_path, "dlib_points' rows of the same clip")->required();
    app.add_option("--frames", range_text, "Only frames FIRST-LAST");
    app.add_option("--json", json_path, "Write the figures as JSON");
    fap::program::parse_command_line(app, argc, argv);
    std::optional<fap::eval::FrameRange> range;
    if (!range_text.empty()) {
        range = fap::eval::parse_frame_range(range_text);
    }
    const auto track = fap::tools::read_track(track_path);
    const auto dlib = fap::eval::read_fgnet_68(dlib_path);  // the same row format
    std::vector<double> pupils, corners, gap;
    std::size_t frames = 0, defined = 0;
    const auto centre = [](const fap::eval::Landmarks& l, std::size_t a) {
        cv::Point2d s(0, 0);
        for (std::size_t k = a; k < a + 6; ++k) {
            s += l[k];
        }
        return s / 6.0;
    };
    for (std::size_t k = 0; k < dlib.size(); ++k) {
        if (range && (k < range->first || k > range->last)) {
            continue;
        }
        const auto it = track.find(static_cast<int>(k));
        if (it == track.end()) {
            continue;
        }
        const fap::eval::Landmarks& d = dlib[k];
        const cv::Point2d right_eye = centre(d, 36), left_eye = centre(d, 42);
        const double iod = cv::norm(left_eye - right_eye);
        if (!(iod > 1)) {
            continue;
        }
        ++frames;
        const fap::tools::TrackedPoints& r = it->second.pts;
        const auto point = [&](const char* fp) -> std::optional<cv::Point2d> {
            const auto p = r.find(fp);
            return p != r.end() && p->second ? std::optional(as_point(*p->second)) : std::nullopt;
        };
        const auto lp = point("3.5"), rp = point("3.6");
        if (lp && rp) {
            ++defined;
            pupils.push_back(cv::norm(*lp - left_eye) / iod);
            pupils.push_back(cv::norm(*rp - right_eye) / iod);
        }
        const auto lc = point("8.3"), rc = point("8.4");
        if (lc && rc) {
            corners.push_back(cv::norm(*lc - d[54]) / iod);
            corners.push_back(cv::norm(*rc - d[48]) / iod);
        }
        const auto up = point("2.2"), lo = point("2.3");
        if (up && lo) {
            gap.push_back(std::abs(cv::norm(*lo - *up) - cv::norm(d[66] - d[62])) / iod);
        }
    }
    if (frames == 0) {
        throw fap::InputError("no frame of '" + track_path + "' has dlib points in '" + dlib_path +
                              "'");
    }
    const double share = static_cast<double>(defined) / static_cast<double>(frames);
    std::printf("%zu frames; pupils defined %.1f %%\n", frames, 100 * share);
    std::printf("| against dlib (IOD) | median | p90 |\n|---|---|---|\n");
    std::printf("| pupils | %.3f | %.3f |\n", quantile(pupils, 0.5), quantile(pupils, 0.9));
    std::printf("| lip corners | %.3f | %.3f |\n", quantile(corners, 0.5), quantile(corners, 0.9));
    std::printf("| inner-lip gap | %.3f | %.3f |\n", quantile(gap, 0.5), quantile(gap, 0.9));
    if (!json_path.empty()) {
        const nlohmann::json j = {{"frames", frames},
                                  {"pupils_defined", share},
                                  {"pupils_median_iod", quantile(pupils, 0.5)},
                                  {"pupils_p90_iod", quantile(pupils, 0.9)},
                                  {"lip_corners_median_iod", quantile(corners, 0.5)},
                                  {"lip_corners_p90_iod", quantile(corners, 0.9)},
                                  {"inner_lip_gap_median_iod", quantile(gap, 0.5)},
                                  {"inner_lip_gap_p90_iod", quantile(gap, 0.9)}};
        fap::write_file_atomically(json_path, j.dump(2) + "\n");
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return fap::program::run_main("compare_dlib", argc, argv, compare);
}
