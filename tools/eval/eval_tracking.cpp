// SPDX-License-Identifier: MIT
// eval_tracking: per-feature pixel error of a tracker_node track.csv against FG-NET 68-point GT.
//
// GT lines are "frame x0 y0 ... x67 y67" (FG-NET point scheme, see
// shared/data/talking_face_gt/README.md); '#' lines are comments. The scoring (errors in px and
// % of the GT inter-ocular distance, groups, the inner-lip gap) is tracking_score.hpp's.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fap/program/run_main.hpp"
#include "tool_json.hpp"
#include "track_csv.hpp"
#include "tracking_score.hpp"

namespace {

using fap::tools::GtFrame;
using fap::tools::Pt;
using fap::tools::ScoredFeature;
using fap::tools::TrackedPoints;

[[noreturn]] void fail(const std::string& msg) { throw std::runtime_error(msg); }

std::map<int, GtFrame> read_gt(const std::string& path) {
    std::ifstream in(path);
    if (!in) {
        fail("cannot read GT '" + path + "'");
    }
    std::map<int, GtFrame> gt;
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
        ++line_no;
        if (line.empty() || line[0] == '#') {
            continue;
        }
        std::istringstream is(line);
        int frame = 0;
        GtFrame g(68);
        if (!(is >> frame)) {
            fail(path + ":" + std::to_string(line_no) + ": expected a frame number");
        }
        for (Pt& p : g) {
            if (!(is >> p.x >> p.y)) {
                fail(path + ":" + std::to_string(line_no) + ": expected 68 x y pairs");
            }
        }
        gt[frame] = g;
    }
    return gt;
}

std::pair<int, int> parse_range(const std::string& text) {
    const auto dash = text.find('-');
    try {
        if (dash == std::string::npos || dash == 0) {
            throw std::invalid_argument(text);
        }
        std::size_t used_a = 0, used_b = 0;
        const int a = std::stoi(text.substr(0, dash), &used_a);
        const int b = std::stoi(text.substr(dash + 1), &used_b);
        if (used_a != dash || used_b != text.size() - dash - 1 || a < 0 || b < a) {
            throw std::invalid_argument(text);
        }
        return {a, b};
    } catch (const std::exception&) {
        throw CLI::ValidationError("--frames", "expected A-B with 0 <= A <= B, got '" + text + "'");
    }
}

int evaluate(int argc, char** argv) {
    CLI::App app{"eval_tracking: compares a tracker_node track.csv with FG-NET 68-point GT"};
    std::string track_path, gt_path, json_path, frames_text;
    std::vector<int> exclude{3977};
    double fps = 25;
    app.add_option("--track", track_path, "tracker_node --track-out CSV")->required();
    app.add_option("--gt", gt_path, "GT text: frame x0 y0 ... x67 y67 per line")->required();
    app.add_option("--frames", frames_text, "Frame range A-B (inclusive); default all GT frames");
    app.add_option("--exclude", exclude, "Frames to leave out (default 3977: broken GT)")
            ->capture_default_str();
    app.add_option("--fps", fps, "Frame rate, for gap lengths in seconds")->capture_default_str();
    app.add_option("--json", json_path, "Also write the figures as JSON");
    fap::program::parse_command_line(app, argc, argv);
    if (fps <= 0) {
        fail("--fps must be > 0");
    }
    const std::map<int, GtFrame> gt = read_gt(gt_path);
    const std::map<int, fap::tools::TrackRow> track = fap::tools::read_track(track_path);
    if (gt.empty()) {
        fail("GT '" + gt_path + "' has no frames");
    }
    int first = gt.begin()->first;
    int last = gt.rbegin()->first;
    if (!frames_text.empty()) {
        std::tie(first, last) = parse_range(frames_text);
    }
    const std::set<int> excluded(exclude.begin(), exclude.end());

    fap::tools::TrackingScore score(fps);
    for (int f = first; f <= last; ++f) {
        const auto g = gt.find(f);
        if (g == gt.end() || excluded.count(f)) {
            continue;
        }
        const auto t = track.find(f);
        if (t == track.end()) {
            score.add(g->second, nullptr, true);
        } else {
            score.add(g->second, &t->second.pts, t->second.state == "lost");
        }
    }
    if (score.frames() == 0) {
        fail("no GT frames in range " + std::to_string(first) + "-" + std::to_string(last));
    }

    nlohmann::ordered_json out;
    out["track"] = track_path;
    out["gt"] = gt_path;
    out["frames"] = {first, last};
    out["frames_evaluated"] = score.frames();
    out["frames_lost"] = score.lost();
    out["longest_lost_s"] = score.longest_lost_s();
    std::printf("frames %d-%d: %zu evaluated (excluded:", first, last, score.frames());
    for (const int e : excluded) {
        std::printf(" %d", e);
    }
    std::printf("), lost %zu, longest lost run %.2f s\n", score.lost(), score.longest_lost_s());
    score.print_table();
    score.write_json(out);
    if (!json_path.empty()) {
        fap::tools::write_json_atomic(json_path, out);
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return fap::program::run_main("eval_tracking", argc, argv, evaluate);
}
