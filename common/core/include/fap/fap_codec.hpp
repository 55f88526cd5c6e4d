// SPDX-License-Identifier: MIT
// Compact coding of FAP frames in the manner of the MPEG-4 FAP coder: quantise, predict, code.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "fap/fap_file.hpp"
#include "fap/fap_frame.hpp"

namespace fap {

/// The largest MPEG-4 fap_quant.
inline constexpr int kMaxFapQuant = 31;

/// Coder settings. Both are fixed for the life of an encoder.
struct CodecConfig {
    /// MPEG-4 fap_quant, 0..31. The step of FAP k is fap_quant * QP(k) (fap_table's quant_step);
    /// 0 codes every value exactly.
    int fap_quant = 1;
    /// An intra frame every `intra_period` frames (>= 0; 0 = only the first frame), so that a
    /// decoder that joins late can start at the next intra frame.
    int intra_period = 25;
    /// Expected timestamp step in ns (>= 0; e.g. 1e9 / fps), used only by the first intra
    /// packet, which has no earlier frame to measure it from; 0 = unknown. Saves ~40 bits on
    /// the first predicted frame. encode_animation() sets it from the animation's fps.
    std::int64_t frame_interval_ns = 0;
};

/// Quantisation step of FAP `fap` (3..68) at `fap_quant` (0..31): QP * fap_quant, or 1 at 0.
/// Decoded values are within step / 2 of the input (rounding to the nearest multiple).
[[nodiscard]] int fap_step(int fap, int fap_quant);

/// Encodes one FapFrame per packet. Intra packets carry everything; predicted packets code
/// each FAP's difference to the previous *reconstruction* (so quantisation errors never drift),
/// predicted from a mirrored or otherwise correlated FAP, with an adaptive binary arithmetic
/// coder. Packets are self-delimiting (the decoder finds their end) and deterministic.
///
///     fap::FapEncoder enc({.fap_quant = 1, .intra_period = 25});
///     fap::FapDecoder dec;
///     for (const auto& f : anim.frames) { auto pkt = enc.encode(f); auto g = dec.decode(pkt); }
class FapEncoder {
public:
    /// Throws std::logic_error (FAP_REQUIRE) if fap_quant is outside 0..31, intra_period < 0 or
    /// frame_interval_ns < 0.
    explicit FapEncoder(CodecConfig config = {});
    ~FapEncoder();
    FapEncoder(FapEncoder&&) noexcept;
    FapEncoder& operator=(FapEncoder&&) noexcept;

    /// One packet for `frame`. Values beyond the table's ranges are coded too (escape codes);
    /// only |value| within step/2 of the int32 limits may be clamped to a representable step.
    [[nodiscard]] std::vector<std::uint8_t> encode(const FapFrame& frame);
    /// Makes the next packet an intra packet (e.g. when a new subscriber appears).
    void force_intra();
    /// What the decoder reconstructs from the last packet.
    [[nodiscard]] const FapFrame& last_reconstruction() const;
    [[nodiscard]] const CodecConfig& config() const;

private:
    struct State;
    std::unique_ptr<State> state_;
};

/// Decodes packets of a FapEncoder. Starts at any intra packet; predicted packets need the
/// packets before them since the last intra packet, in order.
class FapDecoder {
public:
    FapDecoder();
    ~FapDecoder();
    FapDecoder(FapDecoder&&) noexcept;
    FapDecoder& operator=(FapDecoder&&) noexcept;

    /// Decodes exactly one packet. Throws InputError for a corrupt, truncated or over-long
    /// packet, or a predicted packet without a reference (see has_reference()); never reads
    /// outside `packet`. After an error the decoder waits for the next intra packet.
    [[nodiscard]] FapFrame decode(std::span<const std::uint8_t> packet);
    /// Decodes the packet at the start of `bytes` (packets may follow it) and sets `consumed`
    /// to its length. Errors as decode().
    [[nodiscard]] FapFrame decode_prefix(std::span<const std::uint8_t> bytes,
                                         std::size_t& consumed);
    /// True once an intra packet was decoded (and no error happened since).
    [[nodiscard]] bool has_reference() const;
    /// fap_quant (0..31) of the last intra packet decoded; meaningful when has_reference().
    [[nodiscard]] int fap_quant() const;
    /// Forgets the reference; the next packet must be an intra packet.
    void reset();

    /// True if `packet` starts an intra packet (a late joiner skips packets until one is).
    [[nodiscard]] static bool is_intra_packet(std::span<const std::uint8_t> packet);

private:
    struct State;
    std::unique_ptr<State> state_;
};

/// A whole animation as one byte stream: a header ("FAPC", version, fps, fap_quant, intra
/// period, frame count, the animation's version and name) followed by one packet per frame.
[[nodiscard]] std::vector<std::uint8_t> encode_animation(const FapAnimation& anim,
                                                         CodecConfig config = {});
/// Inverse of encode_animation. Throws InputError (naming `source`) for a bad magic or version,
/// a corrupt or truncated packet, a frame count that does not match, or trailing bytes.
[[nodiscard]] FapAnimation decode_animation(std::span<const std::uint8_t> bytes,
                                            const std::string& source = "FAP stream");

/// Header fields of an encode_animation stream (throws InputError like decode_animation).
struct StreamInfo {
    int format_version = 0;
    double fps = 0;
    int fap_quant = 0;
    int intra_period = 0;
    std::uint32_t frame_count = 0;
    std::size_t header_bytes = 0;
};
[[nodiscard]] StreamInfo read_stream_info(std::span<const std::uint8_t> bytes,
                                          const std::string& source = "FAP stream");

}  // namespace fap
