// SPDX-License-Identifier: MIT
// libFuzzer target for the .fap reader: any input either parses or throws FapParseError.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fap/fap_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    try {
        const auto anim = fap::parse_fap(text, "fuzz");
        // Whatever parses must survive the canonical round trip unchanged.
        const auto again = fap::parse_fap(fap::format_fap(anim), "fuzz-canonical");
        if (again.frames != anim.frames) {
            __builtin_trap();
        }
    } catch (const fap::FapParseError&) {
    }
    return 0;
}
