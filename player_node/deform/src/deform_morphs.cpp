// SPDX-License-Identifier: MIT
// Morph target names ("fap:3", "fap:open_jaw@512") and their weighted deltas.
#include "deform_morphs.hpp"

#include <charconv>
#include <string>
#include <utility>

#include "fap/error.hpp"
#include "fap/fap_table.hpp"

namespace player::deform {
namespace {

/// "fap:open_jaw", "fap:3", optionally "@512": the FAP and the value the full target stands for.
std::pair<int, double> parse_morph_name(const std::string& name) {
    if (name.rfind("fap:", 0) != 0) {
        return {0, 0.0};
    }
    std::string body = name.substr(4);
    double unit = 1024.0;
    if (const auto at = body.find('@'); at != std::string::npos) {
        const std::string num = body.substr(at + 1);
        double v = 0;
        const auto res = std::from_chars(num.data(), num.data() + num.size(), v);
        if (res.ec == std::errc() && v != 0) {
            unit = v;
        }
        body = body.substr(0, at);
    }
    int n = 0;
    const auto res = std::from_chars(body.data(), body.data() + body.size(), n);
    if (res.ec != std::errc() || res.ptr != body.data() + body.size()) {
        n = fap::fap_number(body).value_or(0);
    }
    return {n >= 3 && n <= fap::kNumFaps ? n : 0, unit};
}

}  // namespace

Morphs::Morphs(const FaceMesh& mesh) {
    for (const auto& mt : mesh.morph_targets) {
        FAP_REQUIRE(mt.deltas.size() == mesh.positions.size(),
                    "morph target '" << mt.name << "' has " << mt.deltas.size()
                                     << " floats, expected " << mesh.positions.size());
        const auto [n, unit] = parse_morph_name(mt.name);
        deltas_.push_back(mt.deltas);
        fap_.push_back(n);
        unit_value_.push_back(unit);
    }
}

void Morphs::apply(std::span<const float> weights, FapInput& in, std::span<float> out) const {
    for (std::size_t t = 0; t < deltas_.size(); ++t) {
        const int n = fap_[t];
        const double w = n > 0 ? in.value(n) / unit_value_[t] : weights[t];
        if (n > 0) {
            in.by_morph[static_cast<std::size_t>(n)] = true;
        }
        if (w == 0.0) {
            continue;
        }
        const auto wf = static_cast<float>(w);
        const auto& d = deltas_[t];
        for (std::size_t i = 0; i < out.size(); ++i) {
            out[i] += wf * d[i];
        }
    }
}

}  // namespace player::deform
