// SPDX-License-Identifier: MIT
// tracker_node's --track-out CSV read back: per frame its state and the scored points
// (tracking_score.hpp's scored_features) by MPEG-4 id. Shared by eval_tracking and compare_dlib.
#pragma once

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fap/error.hpp"
#include "tracking_score.hpp"

namespace fap::tools {

struct TrackRow {
    std::string state;
    TrackedPoints pts;
};

inline std::vector<std::string> split_csv(const std::string& line) {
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

inline std::map<int, TrackRow> read_track(const std::string& path) {
    std::ifstream in(path);
    if (!in) {
        throw fap::InputError("cannot read track '" + path + "'");
    }
    std::string line;
    if (!std::getline(in, line)) {
        throw fap::InputError("track '" + path + "' is empty, expected a header row");
    }
    const std::vector<std::string> header = split_csv(line);
    std::map<std::string, std::size_t> col;
    for (std::size_t i = 0; i < header.size(); ++i) {
        col[header[i]] = i;
    }
    for (const char* need : {"frame", "state"}) {
        if (!col.count(need)) {
            throw fap::InputError("track '" + path + "': header has no '" + need + "' column");
        }
    }
    auto column = [&](const std::string& fp, char axis) {
        std::string name = "fp" + fp + "_" + axis;
        std::replace(name.begin(), name.end(), '.', '_');
        const auto it = col.find(name);
        if (it == col.end()) {
            throw fap::InputError("track '" + path + "': header has no '" + name + "' column");
        }
        return it->second;
    };
    std::map<int, TrackRow> rows;
    int line_no = 1;
    while (std::getline(in, line)) {
        ++line_no;
        if (line.empty()) {
            continue;
        }
        const std::vector<std::string> cells = split_csv(line);
        if (cells.size() != header.size()) {
            throw fap::InputError(path + ":" + std::to_string(line_no) + ": expected " +
                                  std::to_string(header.size()) + " cells, found " +
                                  std::to_string(cells.size()));
        }
        TrackRow r;
        r.state = cells[col["state"]];
        for (const ScoredFeature& f : scored_features()) {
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

}  // namespace fap::tools
