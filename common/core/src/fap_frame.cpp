// SPDX-License-Identifier: MIT
// FapFrame accessors and range checks against the FAP table.
#include "fap/fap_frame.hpp"

#include <algorithm>
#include <cstdlib>
#include <type_traits>

#include "fap/error.hpp"

namespace fap {
namespace {

std::size_t slot(int fap) {
    FAP_REQUIRE(fap >= 1 && fap <= kNumFaps, "FAP numbers run 1..68, got " << fap);
    return static_cast<std::size_t>(fap - 1);
}

}  // namespace

bool FapFrame::has(int fap) const { return mask.test(slot(fap)); }

std::int32_t FapFrame::value(int fap) const { return values[slot(fap)]; }

void FapFrame::set(int fap, std::int32_t v) {
    FAP_REQUIRE(fap >= 3, "FAP " << fap << " is high-level: use set_viseme / set_expression");
    mask.set(slot(fap));
    values[slot(fap)] = v;
}

void FapFrame::clear(int fap) {
    mask.reset(slot(fap));
    values[slot(fap)] = 0;
    if (fap == 1) {
        viseme = {};
    } else if (fap == 2) {
        expression = {};
    }
}

void FapFrame::set_viseme(const Viseme& v) {
    mask.set(0);
    viseme = v;
}

void FapFrame::set_expression(const Expression& e) {
    mask.set(1);
    expression = e;
}

std::vector<std::string> range_violations(const FapFrame& frame) {
    std::vector<std::string> out;
    auto field = [&](const char* name, int v, int max) {
        if (v < 0 || v > max) {
            out.push_back(std::string(name) + " must be in 0.." + std::to_string(max) + ", got " +
                          std::to_string(v));
        }
    };
    if (frame.has(1)) {
        field("viseme_select1", frame.viseme.select1, kNumVisemes - 1);
        field("viseme_select2", frame.viseme.select2, kNumVisemes - 1);
        field("viseme_blend", frame.viseme.blend, 63);
    }
    if (frame.has(2)) {
        field("expression_select1", frame.expression.select1, kNumExpressions - 1);
        field("expression_intensity1", frame.expression.intensity1, 63);
        field("expression_select2", frame.expression.select2, kNumExpressions - 1);
        field("expression_intensity2", frame.expression.intensity2, 63);
    }
    for (int n = 3; n <= kNumFaps; ++n) {
        if (!frame.has(n)) {
            continue;
        }
        const FapInfo& f = fap_info(n);
        const int v = frame.value(n);
        if (v < f.min_value() || v > f.max_abs_value()) {
            out.push_back("FAP " + std::to_string(n) + " (" + std::string(f.name) +
                          ") must be in " + std::to_string(f.min_value()) + ".." +
                          std::to_string(f.max_abs_value()) + ", got " + std::to_string(v));
        }
    }
    return out;
}

int clamp_to_table(FapFrame& frame) {
    int changed = 0;
    auto clamp = [&changed](auto& v, int lo, int hi) {
        const int c = std::clamp(static_cast<int>(v), lo, hi);
        if (c != static_cast<int>(v)) {
            v = static_cast<std::remove_reference_t<decltype(v)>>(c);
            ++changed;
        }
    };
    if (frame.has(1)) {
        clamp(frame.viseme.select1, 0, kNumVisemes - 1);
        clamp(frame.viseme.select2, 0, kNumVisemes - 1);
        clamp(frame.viseme.blend, 0, 63);
    }
    if (frame.has(2)) {
        clamp(frame.expression.select1, 0, kNumExpressions - 1);
        clamp(frame.expression.intensity1, 0, 63);
        clamp(frame.expression.select2, 0, kNumExpressions - 1);
        clamp(frame.expression.intensity2, 0, 63);
    }
    for (int n = 3; n <= kNumFaps; ++n) {
        if (frame.has(n)) {
            const FapInfo& f = fap_info(n);
            clamp(frame.values[static_cast<std::size_t>(n - 1)], f.min_value(), f.max_abs_value());
        }
    }
    return changed;
}

}  // namespace fap
