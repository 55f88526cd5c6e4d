// SPDX-License-Identifier: MIT
// Adaptive binary arithmetic coder: models, encoder, decoder and the self-delimiting tail.
#include "fap/arithmetic_coder.hpp"

#include "fap/error.hpp"

namespace fap {

namespace {

constexpr std::uint16_t kCountStep = 10;    // one observation, in tenths
constexpr std::uint32_t kCountLimit = 600;  // halve after ~60 observations

// Where the interval [x1, x2] is split: bit 1 takes [x1, mid], bit 0 takes [mid + 1, x2].
// Both halves are non-empty because x2 > x1 holds between symbols and p1 < 65536.
std::uint32_t split(std::uint32_t x1, std::uint32_t x2, std::uint32_t p1) {
    const std::uint64_t range = x2 - x1;
    return x1 + static_cast<std::uint32_t>((range * p1) >> 16);
}

// Shortest tail: the fewest bytes (0..4) P such that every 32-bit value that starts with P lies
// in [x1, x2]. Then the decoder's choices do not depend on what follows the packet.
int tail_length(std::uint32_t x1, std::uint32_t x2, std::uint32_t* prefix) {
    for (int k = 0; k <= 4; ++k) {
        const int shift = 32 - 8 * k;
        const std::uint64_t unit = std::uint64_t{1} << shift;
        const std::uint64_t p = (std::uint64_t{x1} + unit - 1) >> shift;  // ceil(x1 / unit)
        if ((p << shift) + unit - 1 <= x2) {
            if (prefix != nullptr) {
                *prefix = static_cast<std::uint32_t>(p);
            }
            return k;
        }
    }
    FAP_REQUIRE(false, "unreachable: a 4-byte tail always fits, x1=" << x1 << " x2=" << x2);
    return 4;
}

}  // namespace

std::uint32_t AdaptiveBit::p1() const {
    const std::uint32_t total = std::uint32_t{n0_} + n1_;
    std::uint32_t p = (std::uint32_t{n1_} << 16) / total;
    if (p < 1) {
        p = 1;
    } else if (p > kProbOne - 1) {
        p = kProbOne - 1;
    }
    return p;
}

void AdaptiveBit::update(bool bit) {
    if (bit) {
        n1_ = static_cast<std::uint16_t>(n1_ + kCountStep);
    } else {
        n0_ = static_cast<std::uint16_t>(n0_ + kCountStep);
    }
    if (std::uint32_t{n0_} + n1_ > kCountLimit) {
        n0_ = static_cast<std::uint16_t>((n0_ + 1) / 2);
        n1_ = static_cast<std::uint16_t>((n1_ + 1) / 2);
    }
}

void BinaryEncoder::encode(bool bit, std::uint32_t p1) {
    const std::uint32_t mid = split(x1_, x2_, p1);
    if (bit) {
        x2_ = mid;
    } else {
        x1_ = mid + 1;
    }
    while (((x1_ ^ x2_) & 0xFF000000u) == 0) {
        out_.push_back(static_cast<std::uint8_t>(x2_ >> 24));
        x1_ <<= 8;
        x2_ = (x2_ << 8) | 0xFFu;
    }
}

void BinaryEncoder::encode(bool bit, AdaptiveBit& model) {
    encode(bit, model.p1());
    model.update(bit);
}

void BinaryEncoder::encode_bits(std::uint64_t value, int count) {
    FAP_REQUIRE(count >= 0 && count <= 64, "count=" << count << " must be in [0, 64]");
    for (int i = count - 1; i >= 0; --i) {
        encode(((value >> i) & 1U) != 0, kProbHalf);
    }
}

std::vector<std::uint8_t> BinaryEncoder::finish() {
    std::uint32_t prefix = 0;
    const int k = tail_length(x1_, x2_, &prefix);
    for (int i = k - 1; i >= 0; --i) {
        out_.push_back(static_cast<std::uint8_t>(prefix >> (8 * i)));
    }
    std::vector<std::uint8_t> result = std::move(out_);
    out_.clear();
    x1_ = 0;
    x2_ = 0xFFFFFFFFu;
    return result;
}

BinaryDecoder::BinaryDecoder(std::span<const std::uint8_t> bytes) : in_(bytes) {
    for (int i = 0; i < 4; ++i) {
        x_ = (x_ << 8) | next_byte();
    }
}

std::uint8_t BinaryDecoder::next_byte() {
    const std::uint8_t b = read_ < in_.size() ? in_[read_] : std::uint8_t{0};
    ++read_;
    return b;
}

bool BinaryDecoder::decode(std::uint32_t p1) {
    const std::uint32_t mid = split(x1_, x2_, p1);
    const bool bit = x_ <= mid;
    if (bit) {
        x2_ = mid;
    } else {
        x1_ = mid + 1;
    }
    while (((x1_ ^ x2_) & 0xFF000000u) == 0) {
        x1_ <<= 8;
        x2_ = (x2_ << 8) | 0xFFu;
        x_ = (x_ << 8) | next_byte();
        ++shifted_;
    }
    return bit;
}

bool BinaryDecoder::decode(AdaptiveBit& model) {
    const bool bit = decode(model.p1());
    model.update(bit);
    return bit;
}

std::uint64_t BinaryDecoder::decode_bits(int count) {
    FAP_REQUIRE(count >= 0 && count <= 64, "count=" << count << " must be in [0, 64]");
    std::uint64_t v = 0;
    for (int i = 0; i < count; ++i) {
        v = (v << 1) | (decode(kProbHalf) ? 1U : 0U);
    }
    return v;
}

std::size_t BinaryDecoder::finish() const {
    return shifted_ + static_cast<std::size_t>(tail_length(x1_, x2_, nullptr));
}

}  // namespace fap
