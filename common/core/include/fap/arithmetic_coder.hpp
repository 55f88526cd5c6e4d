// SPDX-License-Identifier: MIT
// Adaptive binary arithmetic coding for small, self-delimiting packets (carry-less, 32-bit).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace fap {

/// Probabilities are 16-bit fixed point: p1 is P(bit = 1) * 65536, in [1, 65535].
inline constexpr std::uint32_t kProbOne = 65536;
inline constexpr std::uint32_t kProbHalf = kProbOne / 2;

/// An adaptive estimate of P(bit = 1): Krichevsky-Trofimov counts (0.4 prior per symbol) that
/// are halved when they reach a limit, so the estimate learns fast from a few samples (packets
/// reset their models at every intra frame) and still follows drifting statistics.
class AdaptiveBit {
public:
    /// P(1) = 1/2 with the weight of 0.8 observations.
    constexpr AdaptiveBit() = default;
    /// Starts at P(1) = n1 / (n0 + n1) with the weight of (n0 + n1) / 10 observations, so a
    /// fixed, well-shaped prior can replace the flat one (n0, n1 >= 1, n0 + n1 <= 600).
    constexpr AdaptiveBit(std::uint16_t n0, std::uint16_t n1) : n0_(n0), n1_(n1) {}
    /// P(1) * 65536, clamped to [1, 65535].
    [[nodiscard]] std::uint32_t p1() const;
    void update(bool bit);

private:
    // Counts in tenths of an observation: 4 = the 0.4 prior.
    std::uint16_t n0_ = 4;
    std::uint16_t n1_ = 4;
};

/// Binary arithmetic encoder (the carry-less x1/x2 scheme of lpaq). `finish()` writes the
/// shortest tail that decodes correctly whatever bytes follow it, so packets can be
/// concatenated and the decoder finds the end by itself.
class BinaryEncoder {
public:
    /// Codes `bit` with P(1) = p1 / 65536 (p1 in [1, 65535]).
    void encode(bool bit, std::uint32_t p1);
    /// Codes `bit` with the model's estimate, then updates the model.
    void encode(bool bit, AdaptiveBit& model);
    /// Codes `count` (<= 64) low bits of `value`, most significant first, at P = 1/2.
    void encode_bits(std::uint64_t value, int count);
    /// Ends the packet and returns its bytes; the encoder is empty again afterwards.
    [[nodiscard]] std::vector<std::uint8_t> finish();
    /// Bytes written so far (without the tail `finish()` adds).
    [[nodiscard]] std::size_t size() const { return out_.size(); }

private:
    std::uint32_t x1_ = 0;
    std::uint32_t x2_ = 0xFFFFFFFFu;
    std::vector<std::uint8_t> out_;
};

/// Decoder for BinaryEncoder packets. It never reads outside `bytes`: past the end it sees
/// zeros. `finish()` returns how many bytes the encoder wrote for the symbols decoded so far,
/// which is the packet's length when the input was intact (a larger value means truncation).
class BinaryDecoder {
public:
    explicit BinaryDecoder(std::span<const std::uint8_t> bytes);
    [[nodiscard]] bool decode(std::uint32_t p1);
    [[nodiscard]] bool decode(AdaptiveBit& model);
    [[nodiscard]] std::uint64_t decode_bits(int count);
    /// Length in bytes of the packet that was decoded (may exceed bytes.size() if truncated).
    [[nodiscard]] std::size_t finish() const;

private:
    [[nodiscard]] std::uint8_t next_byte();

    std::span<const std::uint8_t> in_;
    std::size_t read_ = 0;     // bytes pulled into x_ so far (including past the end)
    std::size_t shifted_ = 0;  // bytes the encoder emitted before its tail
    std::uint32_t x1_ = 0;
    std::uint32_t x2_ = 0xFFFFFFFFu;
    std::uint32_t x_ = 0;
};

}  // namespace fap
