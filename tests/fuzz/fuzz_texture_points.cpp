// SPDX-License-Identifier: MIT
// libFuzzer target for the texture-points JSON: any input either parses or throws
// fap::InputError; whatever parses writes out and parses back to the same points.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fap/error.hpp"
#include "fap/texture_points.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    fap::TexturePoints points;
    try {
        points = fap::parse_texture_points(text, "fuzz");
    } catch (const fap::InputError&) {
        return 0;
    }
    const auto again = fap::parse_texture_points(fap::format_texture_points(points), "fuzz-again");
    bool same = again.image == points.image && again.width == points.width &&
                again.height == points.height && again.points.count() == points.points.count();
    for (const auto& info : fap::feature_points()) {
        same = same && again.points.get(info.id) == points.points.get(info.id);
    }
    if (!same) {
        __builtin_trap();
    }
    return 0;
}
