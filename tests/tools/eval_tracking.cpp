// SPDX-License-Identifier: MIT
// eval_tracking: per-feature pixel error of a tracker_node track.csv against FG-NET 68-point GT.
//
// GT lines are "frame x0 y0 ... x67 y67" (FG-NET point scheme, see
// shared/data/talking_face_gt/README.md); '#' lines are comments. Errors are Euclidean pixel
// distances, also as % of the GT inter-ocular (pupil 31-36) distance of the same frame.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tool_json.hpp"

namespace {

struct Pt {
    double x = 0, y = 0;
};
using GtFrame = std::vector<Pt>;  // 68 points
using GtPointFn = std::function<Pt(const GtFrame&)>;

struct Feature {
    std::string fp;  // MPEG-4 id as in the CSV column names ("3.5")
    std::string gt;  // how the GT point is found, for the table
    GtPointFn point;
    bool trusted = true;  // false: the GT itself is unreliable here (lids never close)
};

Pt at(const GtFrame& g, int i) { return g[static_cast<std::size_t>(i)]; }

// "Uppermost" brow point: of the two upper-edge points, the one nearest the middle of the brow.
Pt brow_top(const GtFrame& g, int outer, int up_a, int up_b, int inner) {
    const double mid = (at(g, outer).x + at(g, inner).x) / 2;
    return std::abs(at(g, up_a).x - mid) <= std::abs(at(g, up_b).x - mid) ? at(g, up_a)
                                                                          : at(g, up_b);
}

std::vector<Feature> features() {
    auto idx = [](int i) { return [i](const GtFrame& g) { return at(g, i); }; };
    return {
            {"3.5", "36", idx(36)},
            {"3.6", "31", idx(31)},
            {"3.1", "33", idx(33), false},
            {"3.2", "28", idx(28), false},
            {"3.3", "35", idx(35), false},
            {"3.4", "30", idx(30), false},
            {"4.1", "18", idx(18)},
            {"4.2", "24", idx(24)},
            {"4.3", "16|17", [](const GtFrame& g) { return brow_top(g, 15, 16, 17, 18); }},
            {"4.4", "22|23", [](const GtFrame& g) { return brow_top(g, 21, 22, 23, 24); }},
            {"4.5", "15", idx(15)},
            {"4.6", "21", idx(21)},
            {"8.1", "51", idx(51)},
            {"8.2", "57", idx(57)},
            {"8.3", "54", idx(54)},
            {"8.4", "48", idx(48)},
            {"2.2", "64", idx(64)},
            {"2.3", "61", idx(61)},
            {"9.15", "41", idx(41)},
    };
}

// Groups summarised for comparison with published figures (e.g. dlib on this clip).
const std::vector<std::pair<std::string, std::vector<std::string>>> kGroups{
        {"pupils", {"3.5", "3.6"}},
        {"lip_corners", {"8.3", "8.4"}},
        {"brows", {"4.1", "4.2", "4.3", "4.4", "4.5", "4.6"}},
        {"lips_mid", {"8.1", "8.2", "2.2", "2.3"}},
        {"lids", {"3.1", "3.2", "3.3", "3.4"}},
};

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

struct Row {
    std::string state;
    std::map<std::string, std::optional<Pt>> pts;
};

std::vector<std::string> split_csv(const std::string& line) {
    std::vector<std::string> out;
    std::string cell;
    std::istringstream is(line);
    while (std::getline(is, cell, ',')) {
        out.push_back(cell);
    }
    if (!line.empty() && line.back() == ',') {
        out.emplace_back();
    }
    return out;
}

std::map<int, Row> read_track(const std::string& path, const std::vector<Feature>& feats) {
    std::ifstream in(path);
    if (!in) {
        fail("cannot read track '" + path + "'");
    }
    std::string line;
    if (!std::getline(in, line)) {
        fail("track '" + path + "' is empty, expected a header row");
    }
    const std::vector<std::string> header = split_csv(line);
    std::map<std::string, std::size_t> col;
    for (std::size_t i = 0; i < header.size(); ++i) {
        col[header[i]] = i;
    }
    for (const char* need : {"frame", "state"}) {
        if (!col.count(need)) {
            fail("track '" + path + "': header has no '" + need + "' column");
        }
    }
    auto column = [&](const std::string& fp, char axis) {
        std::string name = "fp" + fp + "_" + axis;
        std::replace(name.begin(), name.end(), '.', '_');
        const auto it = col.find(name);
        if (it == col.end()) {
            fail("track '" + path + "': header has no '" + name + "' column");
        }
        return it->second;
    };
    std::map<int, Row> rows;
    int line_no = 1;
    while (std::getline(in, line)) {
        ++line_no;
        if (line.empty()) {
            continue;
        }
        const std::vector<std::string> cells = split_csv(line);
        if (cells.size() != header.size()) {
            fail(path + ":" + std::to_string(line_no) + ": expected " +
                 std::to_string(header.size()) + " cells, found " + std::to_string(cells.size()));
        }
        Row r;
        r.state = cells[col["state"]];
        for (const Feature& f : feats) {
            const std::string& xs = cells[column(f.fp, 'x')];
            const std::string& ys = cells[column(f.fp, 'y')];
            if (xs.empty() || ys.empty()) {
                r.pts[f.fp] = std::nullopt;
            } else {
                r.pts[f.fp] = Pt{std::stod(xs), std::stod(ys)};
            }
        }
        rows[std::stoi(cells[col["frame"]])] = r;
    }
    return rows;
}

struct Summary {
    std::size_t frames = 0;   // frames evaluated
    std::size_t defined = 0;  // of them, with a tracked point
    double median_px = NAN, mean_px = NAN, p90_px = NAN;
    double median_iod = NAN, mean_iod = NAN, p90_iod = NAN;
    double longest_gap_s = 0;
};

double quantile(std::vector<double> v, double q) {
    if (v.empty()) {
        return NAN;
    }
    std::sort(v.begin(), v.end());
    const double pos = q * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double mean(const std::vector<double>& v) {
    if (v.empty()) {
        return NAN;
    }
    double s = 0;
    for (const double x : v) {
        s += x;
    }
    return s / static_cast<double>(v.size());
}

Summary summarise(const std::vector<double>& px, const std::vector<double>& iod, std::size_t frames,
                  std::size_t longest_gap, double fps) {
    Summary s;
    s.frames = frames;
    s.defined = px.size();
    s.median_px = quantile(px, 0.5);
    s.mean_px = mean(px);
    s.p90_px = quantile(px, 0.9);
    s.median_iod = quantile(iod, 0.5);
    s.mean_iod = mean(iod);
    s.p90_iod = quantile(iod, 0.9);
    s.longest_gap_s = static_cast<double>(longest_gap) / fps;
    return s;
}

nlohmann::ordered_json to_json(const Summary& s) {
    const auto num = fap::tools::number_or_null;
    nlohmann::ordered_json j;
    j["frames"] = s.frames;
    j["defined"] = s.defined;
    j["coverage"] = s.frames ? static_cast<double>(s.defined) / static_cast<double>(s.frames) : 0.0;
    j["median_px"] = num(s.median_px);
    j["mean_px"] = num(s.mean_px);
    j["p90_px"] = num(s.p90_px);
    j["median_iod_pct"] = num(s.median_iod);
    j["mean_iod_pct"] = num(s.mean_iod);
    j["p90_iod_pct"] = num(s.p90_iod);
    j["longest_gap_s"] = s.longest_gap_s;
    return j;
}

void print_row(const std::string& name, const std::string& gt, const Summary& s, bool trusted) {
    std::printf(
            "%-12s %-6s %6zu %7.1f %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f%s\n", name.c_str(),
            gt.c_str(), s.frames,
            s.frames ? 100.0 * static_cast<double>(s.defined) / static_cast<double>(s.frames) : 0.0,
            s.median_px, s.mean_px, s.p90_px, s.median_iod, s.mean_iod, s.p90_iod, s.longest_gap_s,
            trusted ? "" : "  (GT lids never close: do not trust)");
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

}  // namespace

int main(int argc, char** argv) {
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
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    try {
        if (fps <= 0) {
            fail("--fps must be > 0");
        }
        const std::vector<Feature> feats = features();
        const std::map<int, GtFrame> gt = read_gt(gt_path);
        const std::map<int, Row> track = read_track(track_path, feats);
        if (gt.empty()) {
            fail("GT '" + gt_path + "' has no frames");
        }
        int first = gt.begin()->first;
        int last = gt.rbegin()->first;
        if (!frames_text.empty()) {
            std::tie(first, last) = parse_range(frames_text);
        }
        const std::set<int> excluded(exclude.begin(), exclude.end());

        std::map<std::string, std::vector<double>> px, iod;
        std::map<std::string, std::size_t> gap, longest;
        std::size_t frames = 0, lost_run = 0, longest_lost = 0, lost = 0;
        for (int f = first; f <= last; ++f) {
            const auto g = gt.find(f);
            if (g == gt.end() || excluded.count(f)) {
                continue;
            }
            ++frames;
            const auto t = track.find(f);
            const bool is_lost = t == track.end() || t->second.state == "lost";
            lost += is_lost ? 1 : 0;
            lost_run = is_lost ? lost_run + 1 : 0;
            longest_lost = std::max(longest_lost, lost_run);
            const Pt a = at(g->second, 31), b = at(g->second, 36);
            const double iod_px = std::hypot(a.x - b.x, a.y - b.y);
            for (const Feature& feat : feats) {
                std::optional<Pt> p;
                if (t != track.end()) {
                    p = t->second.pts.at(feat.fp);
                }
                if (!p) {
                    longest[feat.fp] = std::max(longest[feat.fp], ++gap[feat.fp]);
                    continue;
                }
                gap[feat.fp] = 0;
                const Pt q = feat.point(g->second);
                const double e = std::hypot(p->x - q.x, p->y - q.y);
                px[feat.fp].push_back(e);
                iod[feat.fp].push_back(100.0 * e / iod_px);
            }
        }
        if (frames == 0) {
            fail("no GT frames in range " + std::to_string(first) + "-" + std::to_string(last));
        }

        nlohmann::ordered_json out;
        out["track"] = track_path;
        out["gt"] = gt_path;
        out["frames"] = {first, last};
        out["frames_evaluated"] = frames;
        out["frames_lost"] = lost;
        out["longest_lost_s"] = static_cast<double>(longest_lost) / fps;
        std::printf("frames %d-%d: %zu evaluated (excluded:", first, last, frames);
        for (const int e : excluded) {
            std::printf(" %d", e);
        }
        std::printf("), lost %zu, longest lost run %.2f s\n", lost,
                    static_cast<double>(longest_lost) / fps);
        std::printf("%-12s %-6s %6s %7s %8s %8s %8s %8s %8s %8s %8s\n", "feature", "gt", "frames",
                    "cover%", "med_px", "mean_px", "p90_px", "med_%iod", "mean_%iod", "p90_%iod",
                    "gap_s");
        for (const Feature& feat : feats) {
            const Summary s = summarise(px[feat.fp], iod[feat.fp], frames, longest[feat.fp], fps);
            print_row("fp" + feat.fp, feat.gt, s, feat.trusted);
            auto j = to_json(s);
            j["gt_points"] = feat.gt;
            j["trusted"] = feat.trusted;
            out["features"][feat.fp] = j;
        }
        std::printf("groups (pooled over their points):\n");
        for (const auto& [name, members] : kGroups) {
            std::vector<double> gp, gi;
            std::size_t gl = 0;
            for (const std::string& m : members) {
                gp.insert(gp.end(), px[m].begin(), px[m].end());
                gi.insert(gi.end(), iod[m].begin(), iod[m].end());
                gl = std::max(gl, longest[m]);
            }
            const Summary s = summarise(gp, gi, frames * members.size(), gl, fps);
            print_row(name, "", s, name != "lids");
            out["groups"][name] = to_json(s);
        }
        if (!json_path.empty()) {
            fap::tools::write_json_atomic(json_path, out);
        }
        return 0;
    } catch (const CLI::Error& e) {
        std::cerr << "eval_tracking: error: " << e.what() << '\n';
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "eval_tracking: error: " << e.what() << '\n';
        return 1;
    }
}
