// SPDX-License-Identifier: MIT
// compare_dlib: a tracker's points (tracker_node --track-out CSV) against dlib's 68 landmarks on
// the same frames (dlib_points' rows, iBUG numbering): per frame the pupils against dlib's eye
// centres, the lip corners against 48 / 54 and the inner-lip gap against 62-66, in dlib's
// inter-ocular distances; medians, p90s and the share of frames with both pupils defined. An
// agreement, not an accuracy: dlib is itself about 0.04 IOD off on franck's pupils. For clips
// without ground truth (another person, another room), comparison only.
// Usage: compare_dlib TRACK.csv DLIB_POINTS.txt [--frames A-B] [--json OUT.json]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/program/run_main.hpp"
#include "pose_reference_core.hpp"

namespace {

using Row = std::map<std::string, std::string>;

// tracker_node's CSV: a header, then a row a frame; every column by name.
std::map<long long, Row> read_track_csv(const std::string& path) {
    std::ifstream in(path);
    if (!in) {
        throw fap::InputError("cannot read the track CSV '" + path + "'");
    }
    std::string line;
    if (!std::getline(in, line) || line.rfind("frame,", 0) != 0) {
        throw fap::InputError("'" + path +
                              "' is not a tracker_node --track-out CSV (no 'frame,...' header)");
    }
    std::vector<std::string> names;
    for (std::stringstream ss(line); std::getline(ss, line, ',');) {
        names.push_back(line);
    }
    std::map<long long, Row> rows;
    std::string text;
    while (std::getline(in, text)) {
        Row r;
        std::size_t i = 0;
        for (std::stringstream ss(text); std::getline(ss, line, ',') && i < names.size(); ++i) {
            r[names[i]] = line;
        }
        try {
            rows[std::stoll(r["frame"])] = std::move(r);
        } catch (const std::exception&) {
            throw fap::InputError("'" + path +
                                  "': a row without a frame number: " + text.substr(0, 40));
        }
    }
    return rows;
}

std::optional<cv::Point2d> point_of(const Row& r, const std::string& fp) {
    const auto x = r.find(fp + "_x");
    const auto y = r.find(fp + "_y");
    if (x == r.end() || y == r.end() || x->second.empty() || y->second.empty()) {
        return std::nullopt;
    }
    try {
        const cv::Point2d p(std::stod(x->second), std::stod(y->second));
        if (std::isfinite(p.x) && std::isfinite(p.y)) {
            return p;
        }
    } catch (const std::exception&) {
    }
    return std::nullopt;
}

double quantile(std::vector<double> v, double q) {
    if (v.empty()) {
        return NAN;
    }
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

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
    const auto track = read_track_csv(track_path);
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
        const auto it = track.find(static_cast<long long>(k));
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
        const Row& r = it->second;
        const auto lp = point_of(r, "fp3_5"), rp = point_of(r, "fp3_6");
        if (lp && rp) {
            ++defined;
            pupils.push_back(cv::norm(*lp - left_eye) / iod);
            pupils.push_back(cv::norm(*rp - right_eye) / iod);
        }
        const auto lc = point_of(r, "fp8_3"), rc = point_of(r, "fp8_4");
        if (lc && rc) {
            corners.push_back(cv::norm(*lc - d[54]) / iod);
            corners.push_back(cv::norm(*rc - d[48]) / iod);
        }
        const auto up = point_of(r, "fp2_2"), lo = point_of(r, "fp2_3");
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
