// SPDX-License-Identifier: MIT
// libFuzzer target for the tracker's init-boxes JSON: any input either parses or throws
// fap::InputError; whatever parses writes out and parses back to the same boxes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fap/error.hpp"
#include "tracker/init_boxes.hpp"

namespace {

bool same_boxes(const tracker::InitBoxes& a, const tracker::InitBoxes& b) {
    return a.left_pupil == b.left_pupil && a.right_pupil == b.right_pupil &&
           a.left_brow == b.left_brow && a.right_brow == b.right_brow && a.nose == b.nose &&
           a.mouth == b.mouth && a.above_lip == b.above_lip && a.upper_lip == b.upper_lip &&
           a.lower_lip == b.lower_lip && a.jaw == b.jaw && a.left_corner == b.left_corner &&
           a.right_corner == b.right_corner && a.jaw_markers == b.jaw_markers;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    tracker::InitBoxes boxes;
    try {
        boxes = tracker::parse_init_boxes(text, "fuzz");
    } catch (const fap::InputError&) {
        return 0;
    }
    const auto again = tracker::parse_init_boxes(tracker::format_init_boxes(boxes), "fuzz-again");
    if (!same_boxes(boxes, again)) {
        __builtin_trap();
    }
    return 0;
}
