// SPDX-License-Identifier: MIT
// libFuzzer target for the FAP coder: arbitrary bytes as a stream and as packets; whatever
// decodes must re-encode and decode back to the same frames.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fap/error.hpp"
#include "fap/fap_codec.hpp"

namespace {

// A decoded stream holds multiples of its steps, so re-encoding it at the same quant is exact.
void stream_round_trip(std::span<const std::uint8_t> bytes) {
    fap::FapAnimation anim;
    fap::StreamInfo info;
    try {
        info = fap::read_stream_info(bytes, "fuzz");
        anim = fap::decode_animation(bytes, "fuzz");
    } catch (const fap::InputError&) {
        return;
    }
    const auto again = fap::decode_animation(
            fap::encode_animation(anim,
                                  {.fap_quant = info.fap_quant, .intra_period = info.intra_period}),
            "fuzz-again");
    if (again.frames != anim.frames || again.name != anim.name || again.version != anim.version) {
        __builtin_trap();
    }
}

// Packets one after another, as a late joiner sees them; each decoded frame re-encodes
// exactly at quant 0.
void packets_round_trip(std::span<const std::uint8_t> bytes) {
    fap::FapDecoder dec;
    fap::FapEncoder enc({.fap_quant = 0, .intra_period = 0});
    fap::FapDecoder check;
    std::size_t pos = 0;
    // Each failed attempt throws, which dominates the run time: 64 attempts an input keep
    // the fuzzer fast and still cover resynchronisation.
    for (int attempts = 0; pos < bytes.size() && attempts < 64; ++attempts) {
        // Skipping what cannot start a stream is what a joiner does, and far cheaper than an
        // exception per byte.
        while (pos < bytes.size() && !dec.has_reference() &&
               !fap::FapDecoder::is_intra_packet(bytes.subspan(pos))) {
            ++pos;
        }
        if (pos == bytes.size()) {
            break;
        }
        std::size_t consumed = 0;
        fap::FapFrame frame;
        try {
            frame = dec.decode_prefix(bytes.subspan(pos), consumed);
        } catch (const fap::InputError&) {
            ++pos;  // resynchronise byte by byte, waiting for an intra packet
            continue;
        }
        pos += consumed;
        if (check.decode(enc.encode(frame)) != frame) {
            __builtin_trap();
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::span<const std::uint8_t> bytes(data, size);
    stream_round_trip(bytes);
    packets_round_trip(bytes);
    return 0;
}
