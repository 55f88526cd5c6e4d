// SPDX-License-Identifier: MIT
// The scoring of tracked MPEG-4 feature points against FG-NET 68-point GT, shared by eval_tracking
// (a track.csv) and eval_robustness (in-process tracking of degraded copies).
//
// Errors are Euclidean pixel distances, also as % of the GT inter-ocular (pupil 31-36) distance of
// the same frame. A point the tracker left undefined is not an error: it lowers the coverage.
// The inner-lip gap is the mouth opening lip sync lives on: the distance between the inner lip
// midpoints, tracked 2.2-2.3 against GT 64-61; its error is |tracked gap - GT gap|.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tool_json.hpp"

namespace fap::tools {

struct Pt {
    double x = 0, y = 0;
};
using GtFrame = std::vector<Pt>;  // 68 points, FG-NET order
/// Tracked points of one frame by MPEG-4 id ("3.5"); nullopt = undefined this frame.
using TrackedPoints = std::map<std::string, std::optional<Pt>>;

inline double distance(Pt a, Pt b) { return std::hypot(a.x - b.x, a.y - b.y); }
inline Pt gt_at(const GtFrame& g, int i) { return g[static_cast<std::size_t>(i)]; }
inline double gt_iod(const GtFrame& g) { return distance(gt_at(g, 31), gt_at(g, 36)); }

struct ScoredFeature {
    std::string fp;  // MPEG-4 id as in the CSV column names ("3.5")
    std::string gt;  // how the GT point is found, for the table
    std::function<Pt(const GtFrame&)> point;
    bool trusted = true;  // false: the GT itself is unreliable here (lids never close)
};

/// "Uppermost" brow point: of the two upper-edge points, the one nearest the middle of the brow.
inline Pt brow_top(const GtFrame& g, int outer, int up_a, int up_b, int inner) {
    const double mid = (gt_at(g, outer).x + gt_at(g, inner).x) / 2;
    return std::abs(gt_at(g, up_a).x - mid) <= std::abs(gt_at(g, up_b).x - mid) ? gt_at(g, up_a)
                                                                                : gt_at(g, up_b);
}

/// The scored points and their GT counterparts.
inline const std::vector<ScoredFeature>& scored_features() {
    static const std::vector<ScoredFeature> kFeatures = [] {
        auto idx = [](int i) { return [i](const GtFrame& g) { return gt_at(g, i); }; };
        return std::vector<ScoredFeature>{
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
    }();
    return kFeatures;
}

/// Groups summarised for comparison with published figures (e.g. dlib on this clip).
inline const std::vector<std::pair<std::string, std::vector<std::string>>>& feature_groups() {
    static const std::vector<std::pair<std::string, std::vector<std::string>>> kGroups{
            {"pupils", {"3.5", "3.6"}},
            {"lip_corners", {"8.3", "8.4"}},
            {"brows", {"4.1", "4.2", "4.3", "4.4", "4.5", "4.6"}},
            {"lips_mid", {"8.1", "8.2", "2.2", "2.3"}},
            {"lids", {"3.1", "3.2", "3.3", "3.4"}},
    };
    return kGroups;
}

/// Linear-interpolated quantile; NaN for no data.
inline double quantile(std::vector<double> v, double q) {
    if (v.empty()) {
        return NAN;
    }
    std::sort(v.begin(), v.end());
    const double pos = q * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

inline double mean(const std::vector<double>& v) {
    if (v.empty()) {
        return NAN;
    }
    double s = 0;
    for (const double x : v) {
        s += x;
    }
    return s / static_cast<double>(v.size());
}

struct Summary {
    std::size_t frames = 0;   // frames evaluated (times the points pooled)
    std::size_t defined = 0;  // of them, with a tracked point
    double median_px = NAN, mean_px = NAN, p90_px = NAN;
    double median_iod = NAN, mean_iod = NAN, p90_iod = NAN;  // % of the IOD
    double longest_gap_s = 0;

    [[nodiscard]] double coverage() const {
        return frames ? static_cast<double>(defined) / static_cast<double>(frames) : 0.0;
    }
};

inline Summary summarise(const std::vector<double>& px, const std::vector<double>& iod,
                         std::size_t frames, std::size_t longest_gap, double fps) {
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

inline nlohmann::ordered_json to_json(const Summary& s) {
    const auto num = number_or_null;
    nlohmann::ordered_json j;
    j["frames"] = s.frames;
    j["defined"] = s.defined;
    j["coverage"] = s.coverage();
    j["median_px"] = num(s.median_px);
    j["mean_px"] = num(s.mean_px);
    j["p90_px"] = num(s.p90_px);
    j["median_iod_pct"] = num(s.median_iod);
    j["mean_iod_pct"] = num(s.mean_iod);
    j["p90_iod_pct"] = num(s.p90_iod);
    j["longest_gap_s"] = s.longest_gap_s;
    return j;
}

/// Per-feature, per-group and inner-lip-gap errors over the frames added.
class TrackingScore {
public:
    explicit TrackingScore(double fps = 25) : fps_(fps) {}

    /// One evaluated frame: its GT, and the tracked points (nullptr: no track row, counts as
    /// lost with every point undefined).
    void add(const GtFrame& g, const TrackedPoints* tracked, bool lost) {
        ++frames_;
        lost = lost || tracked == nullptr;
        lost_ += lost ? 1 : 0;
        lost_run_ = lost ? lost_run_ + 1 : 0;
        longest_lost_ = std::max(longest_lost_, lost_run_);
        const double iod_px = gt_iod(g);
        const auto tracked_point = [&](const std::string& fp) -> std::optional<Pt> {
            if (tracked == nullptr) {
                return std::nullopt;
            }
            const auto it = tracked->find(fp);
            return it == tracked->end() ? std::nullopt : it->second;
        };
        for (const ScoredFeature& feat : scored_features()) {
            const std::optional<Pt> p = tracked_point(feat.fp);
            if (!p) {
                longest_[feat.fp] = std::max(longest_[feat.fp], ++gap_[feat.fp]);
                continue;
            }
            gap_[feat.fp] = 0;
            const double e = distance(*p, feat.point(g));
            px_[feat.fp].push_back(e);
            iod_[feat.fp].push_back(100.0 * e / iod_px);
        }
        const std::optional<Pt> upper = tracked_point("2.2");
        const std::optional<Pt> lower = tracked_point("2.3");
        if (upper && lower) {
            const double e =
                    std::abs(distance(*upper, *lower) - distance(gt_at(g, 64), gt_at(g, 61)));
            lip_gap_px_.push_back(e);
            lip_gap_iod_.push_back(100.0 * e / iod_px);
            lip_gap_run_ = 0;
        } else {
            lip_gap_longest_ = std::max(lip_gap_longest_, ++lip_gap_run_);
        }
    }

    [[nodiscard]] std::size_t frames() const { return frames_; }
    [[nodiscard]] std::size_t lost() const { return lost_; }
    [[nodiscard]] double longest_lost_s() const {
        return static_cast<double>(longest_lost_) / fps_;
    }

    [[nodiscard]] Summary feature(const std::string& fp) const {
        return summarise(values(px_, fp), values(iod_, fp), frames_, values(longest_, fp), fps_);
    }
    /// The points of a group of feature_groups() pooled.
    [[nodiscard]] Summary group(const std::vector<std::string>& members) const {
        std::vector<double> px, iod;
        std::size_t longest = 0;
        for (const std::string& m : members) {
            const auto& a = values(px_, m);
            const auto& b = values(iod_, m);
            px.insert(px.end(), a.begin(), a.end());
            iod.insert(iod.end(), b.begin(), b.end());
            longest = std::max(longest, values(longest_, m));
        }
        return summarise(px, iod, frames_ * members.size(), longest, fps_);
    }
    [[nodiscard]] Summary group(const std::string& name) const {
        for (const auto& [n, members] : feature_groups()) {
            if (n == name) {
                return group(members);
            }
        }
        return {};
    }
    [[nodiscard]] Summary inner_lip_gap() const {
        return summarise(lip_gap_px_, lip_gap_iod_, frames_, lip_gap_longest_, fps_);
    }

    /// "features" (per point), "groups" and "inner_lip_gap" as eval_tracking writes them.
    void write_json(nlohmann::ordered_json& out) const {
        for (const ScoredFeature& feat : scored_features()) {
            auto j = to_json(feature(feat.fp));
            j["gt_points"] = feat.gt;
            j["trusted"] = feat.trusted;
            out["features"][feat.fp] = j;
        }
        for (const auto& [name, members] : feature_groups()) {
            out["groups"][name] = to_json(group(members));
        }
        out["inner_lip_gap"] = to_json(inner_lip_gap());
    }

    /// The per-point and per-group table eval_tracking prints.
    void print_table() const {
        std::printf("%-13s %-6s %6s %7s %8s %8s %8s %8s %8s %8s %8s\n", "feature", "gt", "frames",
                    "cover%", "med_px", "mean_px", "p90_px", "med_%iod", "mean_%iod", "p90_%iod",
                    "gap_s");
        for (const ScoredFeature& feat : scored_features()) {
            print_row("fp" + feat.fp, feat.gt, feature(feat.fp), feat.trusted);
        }
        std::printf("groups (pooled over their points):\n");
        for (const auto& [name, members] : feature_groups()) {
            print_row(name, "", group(members), name != "lids");
        }
        print_row("inner_lip_gap", "64-61", inner_lip_gap(), true);
    }

private:
    template <typename T>
    static T values(const std::map<std::string, T>& m, const std::string& key) {
        const auto it = m.find(key);
        return it == m.end() ? T{} : it->second;
    }

    static void print_row(const std::string& name, const std::string& gt, const Summary& s,
                          bool trusted) {
        std::printf("%-13s %-6s %6zu %7.1f %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f%s\n",
                    name.c_str(), gt.c_str(), s.frames, 100.0 * s.coverage(), s.median_px,
                    s.mean_px, s.p90_px, s.median_iod, s.mean_iod, s.p90_iod, s.longest_gap_s,
                    trusted ? "" : "  (GT lids never close: do not trust)");
    }

    double fps_;
    std::size_t frames_ = 0, lost_ = 0, lost_run_ = 0, longest_lost_ = 0;
    std::map<std::string, std::vector<double>> px_, iod_;
    std::map<std::string, std::size_t> gap_, longest_;
    std::vector<double> lip_gap_px_, lip_gap_iod_;
    std::size_t lip_gap_run_ = 0, lip_gap_longest_ = 0;
};

}  // namespace fap::tools
