// SPDX-License-Identifier: MIT
// `fap_tool info`: prints a JSON summary (header, masked FAPs, per-FAP min/max) of a .fap file.
#include <algorithm>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "fap/fap_file.hpp"
#include "fap_tool_commands.hpp"

namespace fap::tool {
namespace {

nlohmann::ordered_json summarize(const FapAnimation& anim) {
    struct Range {
        std::int32_t min = 0, max = 0;
        int frames = 0;
    };
    std::map<int, Range> ranges;
    for (const FapFrame& f : anim.frames) {
        for (int n = 1; n <= kNumFaps; ++n) {
            if (!f.has(n)) {
                continue;
            }
            // FAP 1/2 are structured; their primary select field stands in for min/max.
            const std::int32_t v = n == 1   ? f.viseme.select1
                                   : n == 2 ? f.expression.select1
                                            : f.value(n);
            auto [it, fresh] = ranges.try_emplace(n, Range{v, v, 0});
            it->second.min = std::min(it->second.min, v);
            it->second.max = std::max(it->second.max, v);
            ++it->second.frames;
        }
    }
    nlohmann::ordered_json j;
    j["version"] = anim.version;
    j["name"] = anim.name;
    j["fps"] = anim.fps;
    j["frames"] = anim.frames.size();
    if (!anim.frames.empty()) {
        j["first_frame_number"] = anim.frames.front().frame_number;
        j["last_frame_number"] = anim.frames.back().frame_number;
    }
    auto masked = nlohmann::ordered_json::array();
    auto per_fap = nlohmann::ordered_json::object();
    auto beyond = nlohmann::ordered_json::array();
    for (const auto& [n, r] : ranges) {
        const FapInfo& info = fap_info(n);
        masked.push_back(n);
        per_fap[std::to_string(n)] = {{"name", info.name},
                                      {"unit", to_string(info.unit)},
                                      {"min", r.min},
                                      {"max", r.max},
                                      {"frames", r.frames}};
        if (n >= 3 && (r.min < info.min_value() || r.max > info.max_abs_value())) {
            beyond.push_back(n);
        }
    }
    j["masked_faps"] = masked;
    j["fap_ranges"] = per_fap;
    j["faps_beyond_table_range"] = beyond;
    return j;
}

}  // namespace

void add_info_command(CLI::App& app, Runner& run) {
    auto* cmd = app.add_subcommand(
            "info",
            "Print a JSON summary: version, name, fps, frames, the FAPs ever masked and "
            "each FAP's min/max. Exits non-zero with file:line: on a malformed file.");
    auto path = std::make_shared<std::string>();
    cmd->add_option("file", *path, "the .fap file")->required();
    cmd->callback([&run, path] {
        run = [path] {
            std::cout << summarize(read_fap_file(*path))
                                 .dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
                      << "\n";
            return 0;
        };
    });
}

}  // namespace fap::tool
