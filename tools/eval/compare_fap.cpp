// SPDX-License-Identifier: MIT
// compare_fap: per FAP and per FAP group, correlation and mean abs error (FAPU) of two .fap files.
//
// Frames are paired by record order (reference frame i + offset with candidate frame i). Only
// FAPs masked in both frames of a pair count. --baseline-first subtracts each file's first-frame
// value, for a candidate whose neutral is the reference's first frame (a tracker run on a render).
// --require FAP:corr>=X / FAP:mae<=X makes it a check: exit 3 naming each figure that misses.
// --where FAP<=X / FAP>=X keeps only the pairs whose reference frame has that FAP within X (after
// the baseline), e.g. the frames of a known animation with the head level or raised.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "fap/error.hpp"
#include "fap/fap_file.hpp"
#include "fap/fap_table.hpp"
#include "fap/program/run_main.hpp"
#include "fap/run_files.hpp"
#include "tool_json.hpp"

namespace {

struct Pairs {
    std::vector<double> a, b;
};

struct Figures {
    std::size_t n = 0;
    double corr = NAN;  // Pearson; NaN when either side is constant
    double mae = NAN;
    double mean_a = NAN, mean_b = NAN;
    double sd_a = NAN, sd_b = NAN;  // population standard deviations: how much each side moves
};

Figures figures(const Pairs& p) {
    Figures f;
    f.n = p.a.size();
    if (f.n == 0) {
        return f;
    }
    double sa = 0, sb = 0, se = 0;
    for (std::size_t i = 0; i < f.n; ++i) {
        sa += p.a[i];
        sb += p.b[i];
        se += std::abs(p.a[i] - p.b[i]);
    }
    const double n = static_cast<double>(f.n);
    f.mean_a = sa / n;
    f.mean_b = sb / n;
    f.mae = se / n;
    double cov = 0, va = 0, vb = 0;
    for (std::size_t i = 0; i < f.n; ++i) {
        cov += (p.a[i] - f.mean_a) * (p.b[i] - f.mean_b);
        va += (p.a[i] - f.mean_a) * (p.a[i] - f.mean_a);
        vb += (p.b[i] - f.mean_b) * (p.b[i] - f.mean_b);
    }
    if (va > 0 && vb > 0) {
        f.corr = cov / std::sqrt(va * vb);
    }
    f.sd_a = std::sqrt(va / n);
    f.sd_b = std::sqrt(vb / n);
    return f;
}

nlohmann::ordered_json to_json(const Figures& f) {
    const auto num = fap::tools::number_or_null;
    return {{"n", f.n},
            {"corr", num(f.corr)},
            {"mae_fapu", num(f.mae)},
            {"mean_ref", num(f.mean_a)},
            {"mean_cand", num(f.mean_b)},
            {"sd_ref", num(f.sd_a)},
            {"sd_cand", num(f.sd_b)}};
}

// The FAP number s[0, end) and the limit after `limit_at` of a --require or --where spec; throws
// `bad` unless both parse whole (a FAP of 3..68, a finite number).
template <typename Bad>
std::pair<int, double> parse_fap_and_limit(const std::string& s, std::size_t end,
                                           std::size_t limit_at, const Bad& bad) {
    try {
        std::size_t used = 0;
        const int fap = std::stoi(s.substr(0, end), &used);
        if (used != end || fap < 3 || fap > fap::kNumFaps) {
            throw bad();
        }
        const std::string num = s.substr(limit_at);
        const double limit = std::stod(num, &used);
        if (used != num.size() || !std::isfinite(limit)) {
            throw bad();
        }
        return {fap, limit};
    } catch (const std::logic_error&) {
        throw bad();
    }
}

// One --require: "49:corr>=0.9" or "49:mae<=5236" (mae in the FAP's units).
struct Requirement {
    int fap = 0;
    bool corr = true;  // else mae
    double limit = 0;
    std::string text;
};

Requirement parse_requirement(const std::string& s) {
    Requirement r;
    r.text = s;
    const auto colon = s.find(':');
    const auto bad = [&] {
        return fap::UsageError("--require '" + s +
                               "': expected FAP:corr>=X or FAP:mae<=X, e.g. 49:corr>=0.9");
    };
    if (colon == std::string::npos) {
        throw bad();
    }
    const std::string rest = s.substr(colon + 1);
    if (rest.rfind("corr>=", 0) == 0) {
        r.corr = true;
    } else if (rest.rfind("mae<=", 0) == 0) {
        r.corr = false;
    } else {
        throw bad();
    }
    std::tie(r.fap, r.limit) = parse_fap_and_limit(s, colon, colon + (r.corr ? 7 : 6), bad);
    return r;
}

// One --where: "48<=8727" or "48>=8728" on the reference frame's value (after the baseline).
struct Condition {
    int fap = 0;
    bool at_most = true;  // else at least
    double limit = 0;

    [[nodiscard]] bool holds(double v) const { return at_most ? v <= limit : v >= limit; }
};

Condition parse_condition(const std::string& s) {
    Condition c;
    const auto op = s.find_first_of("<>");
    const auto bad = [&] {
        return fap::UsageError("--where '" + s +
                               "': expected FAP<=X or FAP>=X, e.g. 48<=8727 (the reference's "
                               "value, in the FAP's units)");
    };
    if (op == std::string::npos || op + 1 >= s.size() || s[op + 1] != '=') {
        throw bad();
    }
    c.at_most = s[op] == '<';
    std::tie(c.fap, c.limit) = parse_fap_and_limit(s, op, op + 2, bad);
    return c;
}

int compare(int argc, char** argv) {
    CLI::App app{"compare_fap: compares a candidate .fap with a reference .fap"};
    std::string ref_path, cand_path, json_path;
    int offset = 0;
    bool baseline_first = false;
    bool per_fap = false;
    app.add_option("reference", ref_path, "Reference .fap (e.g. the file the avatar played)")
            ->required();
    app.add_option("candidate", cand_path, "Candidate .fap (e.g. the tracker's output)")
            ->required();
    app.add_option("--offset", offset, "Reference frame index paired with candidate frame 0")
            ->capture_default_str();
    app.add_flag("--baseline-first", baseline_first,
                 "Subtract each file's first-frame value (candidate neutral = reference frame 0)");
    app.add_flag("--per-fap", per_fap, "Also print one row per FAP");
    app.add_option("--json", json_path, "Also write the figures as JSON");
    std::vector<std::string> require_specs, where_specs;
    app.add_option("--where", where_specs,
                   "Only the frames whose reference has FAP<=X or FAP>=X (after the baseline), "
                   "e.g. 48<=8727 for a head pitched down by 5 degrees at most; repeatable, all "
                   "must hold (a frame without that FAP is left out)");
    app.add_option("--require", require_specs,
                   "A figure that must be met, FAP:corr>=X or FAP:mae<=X (mae in the FAP's units); "
                   "repeatable. Any miss (or a FAP with no pairs) exits 3");
    fap::program::parse_command_line(app, argc, argv);
    std::vector<Requirement> requirements;
    std::vector<Condition> conditions;
    for (const std::string& spec : require_specs) {
        requirements.push_back(parse_requirement(spec));
    }
    for (const std::string& spec : where_specs) {
        conditions.push_back(parse_condition(spec));
    }
    // The --json file is renamed onto its name at the end: it must be neither input.
    fap::RunFiles files;
    files.input("reference", ref_path);
    files.input("candidate", cand_path);
    files.output("--json", json_path);
    files.check_names();
    files.check();
    const fap::FapAnimation ref = fap::read_fap_file(ref_path);
    const fap::FapAnimation cand = fap::read_fap_file(cand_path);
    if (offset < 0 || static_cast<std::size_t>(offset) >= ref.frames.size()) {
        throw fap::InputError("--offset " + std::to_string(offset) + " is outside the " +
                              std::to_string(ref.frames.size()) + " reference frames");
    }
    const std::size_t n =
            std::min(ref.frames.size() - static_cast<std::size_t>(offset), cand.frames.size());
    std::array<double, fap::kNumFaps + 1> base_ref{}, base_cand{};
    if (baseline_first) {
        for (int k = 3; k <= fap::kNumFaps; ++k) {
            base_ref[static_cast<std::size_t>(k)] =
                    ref.frames[static_cast<std::size_t>(offset)].value(k);
            base_cand[static_cast<std::size_t>(k)] =
                    cand.frames.empty() ? 0 : cand.frames[0].value(k);
        }
    }
    std::array<Pairs, fap::kNumFaps + 1> per;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const fap::FapFrame& a = ref.frames[i + static_cast<std::size_t>(offset)];
        const fap::FapFrame& b = cand.frames[i];
        const bool selected =
                std::all_of(conditions.begin(), conditions.end(), [&](const Condition& c) {
                    return a.has(c.fap) &&
                           c.holds(a.value(c.fap) - base_ref[static_cast<std::size_t>(c.fap)]);
                });
        if (!selected) {
            continue;
        }
        ++kept;
        for (int k = 3; k <= fap::kNumFaps; ++k) {
            if (a.has(k) && b.has(k)) {
                const auto ku = static_cast<std::size_t>(k);
                per[ku].a.push_back(a.value(k) - base_ref[ku]);
                per[ku].b.push_back(b.value(k) - base_cand[ku]);
            }
        }
    }
    nlohmann::ordered_json out;
    out["reference"] = ref_path;
    out["candidate"] = cand_path;
    out["frames_paired"] = n;
    out["offset"] = offset;
    out["baseline_first"] = baseline_first;
    out["where"] = where_specs;
    out["frames_kept"] = kept;
    std::printf("%zu frames paired (reference %zu, candidate %zu, offset %d%s)\n", n,
                ref.frames.size(), cand.frames.size(), offset,
                baseline_first ? ", first-frame baseline removed" : "");
    if (!conditions.empty()) {
        std::string all;
        for (const std::string& w : where_specs) {
            all += (all.empty() ? "" : " and ") + w;
        }
        std::printf("%zu of them where %s\n", kept, all.c_str());
    }
    std::printf("%-6s %-8s %8s %7s %9s %9s %9s\n", "group", "faps", "pairs", "corr", "mae_fapu",
                "mean_ref", "mean_cand");
    for (int g = 2; g <= fap::kNumFapGroups; ++g) {
        const auto [lo, hi] = fap::fap_group_range(g);
        Pairs pooled;
        std::vector<double> corrs;
        for (int k = lo; k <= hi; ++k) {
            const Pairs& p = per[static_cast<std::size_t>(k)];
            pooled.a.insert(pooled.a.end(), p.a.begin(), p.a.end());
            pooled.b.insert(pooled.b.end(), p.b.begin(), p.b.end());
        }
        const Figures f = figures(pooled);
        auto j = to_json(f);
        j["faps"] = {lo, hi};
        out["groups"][std::to_string(g)] = j;
        if (f.n == 0) {
            continue;
        }
        std::printf("%-6d %3d-%-4d %8zu %7.3f %9.1f %9.1f %9.1f\n", g, lo, hi, f.n, f.corr, f.mae,
                    f.mean_a, f.mean_b);
    }
    for (int k = 3; k <= fap::kNumFaps; ++k) {
        const Figures f = figures(per[static_cast<std::size_t>(k)]);
        if (f.n == 0) {
            continue;
        }
        auto j = to_json(f);
        j["name"] = std::string(fap::fap_info(k).name);
        j["unit"] = std::string(fap::to_string(fap::fap_info(k).unit));
        out["faps"][std::to_string(k)] = j;
        if (per_fap) {
            std::printf("  fap %2d %-22s %6zu %7.3f %9.1f %9.1f %9.1f\n", k,
                        std::string(fap::fap_info(k).name).c_str(), f.n, f.corr, f.mae, f.mean_a,
                        f.mean_b);
        }
    }
    if (!json_path.empty()) {
        fap::tools::write_json_atomic(json_path, out);
    }
    int missed = 0;
    for (const Requirement& q : requirements) {
        const Figures f = figures(per[static_cast<std::size_t>(q.fap)]);
        const double v = q.corr ? f.corr : f.mae;
        const bool ok = f.n > 0 && std::isfinite(v) && (q.corr ? v >= q.limit : v <= q.limit);
        std::printf("%s %s (measured %s %.4g over %zu pairs)\n", ok ? "ok  " : "FAIL",
                    q.text.c_str(), q.corr ? "corr" : "mae", v, f.n);
        missed += ok ? 0 : 1;
    }
    return missed > 0 ? 3 : 0;
}

}  // namespace

int main(int argc, char** argv) {
    return fap::program::run_main("compare_fap", argc, argv, compare);
}
