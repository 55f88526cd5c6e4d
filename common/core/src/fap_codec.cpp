// SPDX-License-Identifier: MIT
// FAP frame coder: quantisation, intra/predicted packets, context modelling and stream framing.
#include "fap/fap_codec.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "fap/arithmetic_coder.hpp"
#include "fap/error.hpp"
#include "fap/fap_table.hpp"

namespace fap {

namespace {

// ---------------------------------------------------------------------------------------------
// [SECTION] Constants and the FAP partner table

constexpr int kPacketVersion = 3;         // 4 bits in every intra packet
constexpr int kStreamVersion = 2;         // 1 byte in the stream header
constexpr std::uint32_t kIntraP1 = 4096;  // fixed P(intra) = 1/16: a P packet pays 0.09 bit
constexpr int kUnaryBins = 3;             // magnitudes 1..3 get their own adaptive bins
constexpr int kEgContexts = 24;           // adaptive Exp-Golomb prefix bins (escape for the rest)
constexpr int kFirstLowLevel = 2;         // index of FAP 3
constexpr std::int64_t kPartnerBias = 2;  // a non-anatomical partner must prove itself by this
constexpr std::int64_t kScaledBias = 16;  // a scaled pairing must prove itself by this
// Ratios r = num / den of the scaled pairings e_k ~ r * e_j besides r = 1: FAPs that move in
// opposite directions (the jaw opens, the lower lip's raise goes negative) or by half as much.
constexpr int kNumRatios = 5;
constexpr std::array<std::array<std::int64_t, 2>, kNumRatios> kRatios{
        {{-1, 1}, {1, 2}, {-1, 2}, {2, 1}, {-2, 1}}};
std::int64_t scaled(std::int64_t e, int r) {
    return e * kRatios[static_cast<std::size_t>(r)][0] / kRatios[static_cast<std::size_t>(r)][1];
}
constexpr std::int64_t kMaxResidual = std::int64_t{1} << 40;  // far beyond any int32 difference
constexpr std::array<std::int64_t, 8> kCommonIntervals{40'000'000, 100'000'000, 33'333'333,
                                                       33'366'667, 41'666'667,  20'000'000,
                                                       16'666'667, 66'666'667};
constexpr std::uint32_t kCommonIntervalP1 = 3 * kProbOne / 4;
constexpr std::array<char, 4> kMagic{'F', 'A', 'P', 'C'};

// FAP pairs (a, b), 1-based, a < b: b is predicted from a, which is coded first.
using FapTable = std::array<std::int8_t, kNumFaps>;
template <std::size_t N>
constexpr FapTable table_of(const std::array<std::pair<int, int>, N>& pairs) {
    FapTable p{};
    for (auto& x : p) {
        x = -1;
    }
    for (const auto& [a, b] : pairs) {
        p[static_cast<std::size_t>(b - 1)] = static_cast<std::int8_t>(a - 1);
    }
    return p;
}

// The FAP whose value (intra) or prediction error (predicted frames) is the best a-priori
// predictor of FAP i+1: its mirror on the other side of the face, or for the outer lip its inner
// lip twin. Always a lower FAP, so it is coded first. -1: none.
constexpr FapTable make_partners() {
    FapTable p = table_of(std::array<std::pair<int, int>, 19>{{{6, 7},
                                                               {8, 9},
                                                               {10, 11},
                                                               {12, 13},
                                                               {19, 20},
                                                               {21, 22},
                                                               {23, 24},
                                                               {25, 26},
                                                               {27, 28},
                                                               {29, 30},
                                                               {31, 32},
                                                               {33, 34},
                                                               {35, 36},
                                                               {37, 38},
                                                               {39, 40},
                                                               {41, 42},
                                                               {61, 62},
                                                               {65, 66},
                                                               {67, 68}}});
    for (int fap = 51; fap <= 60; ++fap) {  // outer lip 51..60 <-> inner lip 4..13
        p[static_cast<std::size_t>(fap - 1)] = static_cast<std::int8_t>(fap - 47 - 1);
    }
    return p;
}
constexpr FapTable kPartner = make_partners();

// Intra frames also try a neighbour on the same side when a FAP has no masked partner: the
// middle of a lip for its left point, the top eyelid for the bottom one, the inner brow for
// the middle one and the middle for the outer one.
constexpr FapTable kNeighbour = table_of(std::array<std::pair<int, int>, 10>{{{4, 8},
                                                                              {5, 10},
                                                                              {19, 21},
                                                                              {20, 22},
                                                                              {31, 33},
                                                                              {32, 34},
                                                                              {33, 35},
                                                                              {34, 36},
                                                                              {51, 55},
                                                                              {52, 57}}});

// Outer-lip FAPs that intra frames predict in a parallelogram: from an outer-lip neighbour or
// mirror j plus how the inner-lip twins differ, q[j] + q[twin(k)] - q[twin(j)]. When the outer
// lip moves like the inner lip, that leaves only how it bends differently.
constexpr FapTable kPlanarBase = table_of(std::array<std::pair<int, int>, 6>{
        {{53, 54}, {51, 55}, {55, 56}, {52, 57}, {57, 58}, {59, 60}}});

std::size_t idx(int i) { return static_cast<std::size_t>(i); }

// A fixed prior for an adaptive bit: P(1) = p1 with the weight of `weight` observations.
constexpr AdaptiveBit prior(double p1, double weight) {
    const double n1 = p1 * weight * 10 + 0.5;
    const double n0 = (1 - p1) * weight * 10 + 0.5;
    return {static_cast<std::uint16_t>(n0 < 1 ? 1 : n0),
            static_cast<std::uint16_t>(n1 < 1 ? 1 : n1)};
}

// ---------------------------------------------------------------------------------------------
// [SECTION] Models and coding state

struct MagnitudeModel {
    AdaptiveBit sign;
    std::array<AdaptiveBit, kUnaryBins> unary;
    std::array<AdaptiveBit, kEgContexts> eg;
    // The top mantissa bit of an escape, by its exponent: magnitudes fall off within an octave.
    std::array<AdaptiveBit, kEgContexts> mantissa_top;
};

struct ByteModel {
    std::array<AdaptiveBit, 255> node;
};

// Viseme select1/select2/blend, expression select1/intensity1/select2/intensity2.
constexpr int kNumFields = 7;
// viseme_def, init_face, expression_def.
constexpr int kNumFlags = 3;

// Every adaptive model of a packet stream. All of them restart at each intra packet, which is
// what lets a decoder join there.
struct Models {
    std::array<AdaptiveBit, kNumFapGroups> group_any;
    std::array<AdaptiveBit, kNumFapGroups> group_all;
    std::array<AdaptiveBit, kNumFapGroups> group_changed;
    // By the previous bit of the group (masks come in runs) and the partner's bit (faces are
    // animated symmetrically): 0/1 = no partner, 2/3 = partner unmasked, 4/5 = partner masked.
    std::array<AdaptiveBit, 6> mask_bit;
    AdaptiveBit mask_changed;

    AdaptiveBit header_zero;
    MagnitudeModel header_mag;
    AdaptiveBit frame_step_zero;
    MagnitudeModel frame_step_mag;
    AdaptiveBit time_step_zero;
    MagnitudeModel time_step_mag;

    std::array<ByteModel, kNumFields> field;
    std::array<AdaptiveBit, kNumFields> field_changed;
    std::array<AdaptiveBit, kNumFlags> flag;

    // Intra values: by whether a partner or neighbour predicts the FAP.
    std::array<AdaptiveBit, 2> intra_zero;
    std::array<MagnitudeModel, 2> intra_mag;
    // Predicted frames: zero flag per FAP, per "was the previous difference zero" and per
    // whether the guess is a paired FAP's error whose own difference was zero / non-zero, one
    // shared magnitude model (it learns from all FAPs, which matters between intra resets).
    std::array<std::array<AdaptiveBit, 6>, kNumFaps> p_zero;
    std::array<MagnitudeModel, 3> p_mag;  // by the size of the FAP's previous difference
    // By the sign of the FAP's previous difference and of the guess (motion keeps direction).
    std::array<AdaptiveBit, 9> p_sign;
};

// The state every packet stream restarts from at an intra packet: fixed priors shaped like
// typical FAP streams (mostly unchanged masks, regular frames, many zero differences), so the
// first frames after a restart cost less than with flat priors.
Models initial_models() {
    Models m;
    // How often an MPEG-4 face animation uses each group (visemes/expressions, jaw and inner
    // lip, eyes, brows, cheeks, tongue, head, outer lip, nose, ears): a general shape, not a fit.
    constexpr std::array<double, kNumFapGroups> kGroupUsed{0.3, 0.9, 0.8, 0.8, 0.5,
                                                           0.1, 0.7, 0.8, 0.3, 0.1};
    for (int g = 0; g < kNumFapGroups; ++g) {
        m.group_any[idx(g)] = prior(kGroupUsed[idx(g)], 2);
    }
    m.group_all.fill(prior(0.8, 2));
    m.group_changed.fill(prior(0.2, 2));
    m.mask_bit[0] = prior(0.2, 2);
    m.mask_bit[1] = prior(0.8, 2);
    m.mask_bit[2] = prior(0.05, 4);
    m.mask_bit[3] = prior(0.1, 4);
    m.mask_bit[4] = prior(0.9, 4);
    m.mask_bit[5] = prior(0.95, 4);
    m.mask_changed = prior(0.05, 4);
    m.frame_step_zero = prior(0.05, 4);
    m.time_step_zero = prior(0.1, 4);
    m.field_changed.fill(prior(0.2, 2));
    for (auto& z : m.p_zero) {
        z[0] = prior(0.6, 2);
        z[1] = prior(0.25, 2);
        z[2] = prior(0.3, 2);  // a paired FAP that did not move: this one probably did not either
        z[3] = prior(0.1, 2);
        z[4] = prior(0.6, 2);
        z[5] = prior(0.25, 2);
    }
    m.intra_zero[1] = prior(0.3, 2);
    for (auto& mm : m.p_mag) {
        mm.unary.fill(prior(0.6, 2));
        mm.eg.fill(prior(0.6, 2));
        mm.mantissa_top.fill(prior(0.4, 4));
    }
    for (auto& mm : m.intra_mag) {
        mm.unary.fill(prior(0.7, 2));
        mm.eg.fill(prior(0.7, 2));
    }
    return m;
}

// What one packet carries, in the quantised domain.
struct Symbols {
    bool intra = false;
    int fap_quant = 0;
    std::uint32_t frame_number = 0;
    std::int64_t timestamp_ns = 0;
    std::bitset<kNumFaps> mask;
    std::array<std::int64_t, kNumFaps> q{};  // quantised values; 0 where unmasked
    Viseme viseme;
    Expression expression;
};

// The state encoder and decoder keep in lockstep.
struct CodingState {
    bool have_reference = false;
    int fap_quant = 0;
    std::uint32_t frame_number = 0;
    std::int64_t timestamp_ns = 0;
    std::int64_t interval_ns = 0;  // timestamp step of the last frame
    std::bitset<kNumFaps> mask;
    std::array<std::int64_t, kNumFaps> q{};  // the last reconstruction, quantised
    Viseme viseme;
    Expression expression;

    Models models;
    std::array<std::uint8_t, kNumFaps> last_zero{};
    std::array<std::uint8_t, kNumFaps> last_sign{};  // sign_class of the previous difference
    std::array<std::uint8_t, kNumFaps> last_size{};  // 0: |d| <= 1, 1: <= 8, 2: larger
    // Backward-adaptive choice of the FAP whose prediction error predicts FAP k's: the summed
    // |error| alone and against each earlier FAP j since the last intra packet.
    std::array<std::int64_t, kNumFaps> cost_alone{};
    // Temporal alternative: the FAP's own previous error (constant velocity), and its cost.
    std::array<std::int64_t, kNumFaps> last_err{};
    std::array<std::int64_t, kNumFaps> cost_vel{};
    std::array<std::array<std::int64_t, kNumFaps>, kNumFaps> cost_pair{};
    // The same against kRatios[r] x FAP j's error.
    std::array<std::array<std::array<std::int64_t, kNumFaps>, kNumFaps>, kNumRatios> cost_scaled{};

    void restart_models() {
        models = initial_models();
        last_zero.fill(1);
        last_sign.fill(0);
        last_size.fill(0);
        cost_alone.fill(0);
        last_err.fill(0);
        cost_vel.fill(0);
        for (auto& row : cost_pair) {
            row.fill(0);
        }
        for (auto& table : cost_scaled) {
            for (auto& row : table) {
                row.fill(0);
            }
        }
    }
};

// ---------------------------------------------------------------------------------------------
// [SECTION] Symmetric coding: the same code encodes (Io reads the values) and decodes (Io writes
// them), so the two sides cannot drift apart.

class EncodeIo {
public:
    static constexpr bool kDecoding = false;
    void bit(bool& b, AdaptiveBit& m) { enc_.encode(b, m); }
    void fixed(bool& b, std::uint32_t p1) { enc_.encode(b, p1); }
    void bits(std::uint64_t& v, int count) { enc_.encode_bits(v, count); }
    [[nodiscard]] std::vector<std::uint8_t> finish() { return enc_.finish(); }

private:
    BinaryEncoder enc_;
};

class DecodeIo {
public:
    static constexpr bool kDecoding = true;
    explicit DecodeIo(std::span<const std::uint8_t> bytes) : dec_(bytes) {}
    void bit(bool& b, AdaptiveBit& m) { b = dec_.decode(m); }
    void fixed(bool& b, std::uint32_t p1) { b = dec_.decode(p1); }
    void bits(std::uint64_t& v, int count) { v = dec_.decode_bits(count); }
    [[nodiscard]] std::size_t finish() const { return dec_.finish(); }

private:
    BinaryDecoder dec_;
};

[[noreturn]] void corrupt(const std::string& what) {
    throw InputError("corrupt FAP packet: " + what);
}

// 0: zero, 1: positive, 2: negative.
int sign_class(std::int64_t v) { return v == 0 ? 0 : v > 0 ? 1 : 2; }

std::uint64_t magnitude(std::int64_t v) {
    const auto u = static_cast<std::uint64_t>(v);
    return v < 0 ? 0 - u : u;
}

// A magnitude >= 1: adaptive unary bins for 1..kUnaryBins, then an Exp-Golomb escape with
// adaptive prefix bins, which reaches any 64-bit value (no range limit, no failure).
template <class Io>
void code_magnitude(Io& io, MagnitudeModel& mm, std::uint64_t& mag) {
    for (int i = 0; i < kUnaryBins; ++i) {
        bool more = mag > static_cast<std::uint64_t>(i + 1);
        io.bit(more, mm.unary[idx(i)]);
        if (!more) {
            mag = static_cast<std::uint64_t>(i + 1);
            return;
        }
    }
    std::uint64_t m1 = mag - kUnaryBins;  // >= 1; m1 = 2^e + mantissa
    int e = 0;
    if constexpr (!Io::kDecoding) {
        e = static_cast<int>(std::bit_width(m1)) - 1;
    }
    for (int i = 0;; ++i) {
        bool one = i < e;
        io.bit(one, mm.eg[idx(std::min(i, kEgContexts - 1))]);
        if (!one) {
            e = i;
            break;
        }
        if constexpr (Io::kDecoding) {
            if (i >= 62) {
                corrupt("escape code longer than 62 bits");
            }
        }
    }
    std::uint64_t mantissa = m1 - (std::uint64_t{1} << e);
    if (e > 0) {
        bool top = ((mantissa >> (e - 1)) & 1U) != 0;
        io.bit(top, mm.mantissa_top[idx(std::min(e, kEgContexts - 1))]);
        std::uint64_t low = mantissa & ((std::uint64_t{1} << (e - 1)) - 1);
        io.bits(low, e - 1);
        mantissa = (top ? std::uint64_t{1} << (e - 1) : 0) | low;
    } else {
        mantissa = 0;
    }
    if constexpr (Io::kDecoding) {
        mag = (std::uint64_t{1} << e) + mantissa + kUnaryBins;
    }
}

// The zero flag in front of every integer; false (and v = 0) when the value is zero.
template <class Io, class Int>
bool code_nonzero(Io& io, AdaptiveBit& zero, Int& v) {
    bool nonzero = v != 0;
    io.bit(nonzero, zero);
    if (!nonzero) {
        v = 0;
    }
    return nonzero;
}

template <class Io>
void code_unsigned(Io& io, AdaptiveBit& zero, MagnitudeModel& mm, std::uint64_t& v) {
    if (code_nonzero(io, zero, v)) {
        code_magnitude(io, mm, v);
    }
}

template <class Io>
void code_signed_rest(Io& io, MagnitudeModel& mm, AdaptiveBit& sign, std::int64_t& v);

template <class Io>
void code_signed(Io& io, AdaptiveBit& zero, MagnitudeModel& mm, std::int64_t& v) {
    if (code_nonzero(io, zero, v)) {
        code_signed_rest(io, mm, mm.sign, v);
    }
}

// Sign and magnitude of a non-zero value.
template <class Io>
void code_signed_rest(Io& io, MagnitudeModel& mm, AdaptiveBit& sign, std::int64_t& v) {
    bool negative = v < 0;
    io.bit(negative, sign);
    std::uint64_t mag = magnitude(v);
    code_magnitude(io, mm, mag);
    if constexpr (Io::kDecoding) {
        constexpr std::uint64_t kMin = std::uint64_t{1} << 63;
        if (mag > kMin || (!negative && mag == kMin)) {
            corrupt("integer beyond 64 bits");
        }
        v = static_cast<std::int64_t>(negative ? 0 - mag : mag);
    }
}

// Timestamps in ns are often round decimal numbers (40 000 000 at 25 fps): code whether the
// value is zero, the count of its trailing decimal zeros (5 bits), then the rest.
template <class Io>
void code_decimal(Io& io, Models& m, std::int64_t& v) {
    if (!code_nonzero(io, m.header_zero, v)) {
        return;
    }
    std::uint64_t zeros = 0;
    std::int64_t rest = v;
    if constexpr (!Io::kDecoding) {
        while (zeros < 18 && rest % 10 == 0) {
            rest /= 10;
            ++zeros;
        }
    }
    io.bits(zeros, 5);
    bool negative = rest < 0;
    io.bit(negative, m.header_mag.sign);
    std::uint64_t mag = magnitude(rest);
    code_magnitude(io, m.header_mag, mag);
    if constexpr (Io::kDecoding) {
        if (zeros > 18) {
            corrupt("decimal exponent " + std::to_string(zeros) + " > 18");
        }
        constexpr std::uint64_t kMin = std::uint64_t{1} << 63;
        if (mag > kMin || (!negative && mag == kMin)) {
            corrupt("integer beyond 64 bits");
        }
        std::int64_t scaled = static_cast<std::int64_t>(negative ? 0 - mag : mag);
        for (std::uint64_t i = 0; i < zeros; ++i) {
            if (__builtin_mul_overflow(scaled, std::int64_t{10}, &scaled)) {
                corrupt("timestamp beyond 64 bits");
            }
        }
        v = scaled;
    }
}

template <class Io>
void code_byte(Io& io, ByteModel& bm, std::uint8_t& v) {
    unsigned node = 1;
    for (int i = 7; i >= 0; --i) {
        bool b = ((v >> i) & 1U) != 0;
        io.bit(b, bm.node[node - 1]);
        node = node * 2 + (b ? 1U : 0U);
    }
    v = static_cast<std::uint8_t>(node - 256);
}

// A field of FAP 1/2: in an intra packet coded outright, otherwise as "changed?" then the value.
template <class Io>
void code_field(Io& io, Models& m, bool intra, int f, std::uint8_t ref, std::uint8_t& v) {
    if (!intra) {
        bool changed = v != ref;
        io.bit(changed, m.field_changed[idx(f)]);
        if (!changed) {
            v = ref;
            return;
        }
    }
    code_byte(io, m.field[idx(f)], v);
}

template <class Io>
void code_flag(Io& io, Models& m, int f, bool& v) {
    io.bit(v, m.flag[idx(f)]);
}

// One mask group, as MPEG-4 does it: none / all / explicit bits.
template <class Io>
void code_group_mask(Io& io, Models& m, int group, std::bitset<kNumFaps>& mask) {
    const auto [first, last] = fap_group_range(group + 1);
    bool any = false;
    bool all = true;
    for (int f = first; f <= last; ++f) {
        any = any || mask[idx(f - 1)];
        all = all && mask[idx(f - 1)];
    }
    io.bit(any, m.group_any[idx(group)]);
    if (any) {
        io.bit(all, m.group_all[idx(group)]);
    }
    bool prev = true;
    for (int f = first; f <= last; ++f) {
        bool b = any && (all || mask[idx(f - 1)]);
        if (any && !all) {
            const int pf = kPartner[idx(f - 1)];
            const int ctx = (pf < 0 ? 0 : mask[idx(pf)] ? 4 : 2) + (prev ? 1 : 0);
            io.bit(b, m.mask_bit[idx(ctx)]);
        }
        mask[idx(f - 1)] = b;
        prev = b;
    }
}

template <class Io>
void check_value(std::int64_t q, int fap_index, int fap_quant) {
    if constexpr (Io::kDecoding) {
        const std::int64_t v = q * fap_step(fap_index + 1, fap_quant);
        if (v < std::numeric_limits<std::int32_t>::min() ||
            v > std::numeric_limits<std::int32_t>::max()) {
            corrupt("FAP " + std::to_string(fap_index + 1) + " decodes to " + std::to_string(v) +
                    ", beyond int32");
        }
    }
}

template <class Io>
void code_intra_values(Io& io, CodingState& st, Symbols& s) {
    Models& m = st.models;
    for (int k = kFirstLowLevel; k < kNumFaps; ++k) {
        if (!s.mask[idx(k)]) {
            continue;
        }
        int p = kPartner[idx(k)];
        if (p < 0 || !s.mask[idx(p)]) {
            p = kNeighbour[idx(k)];
        }
        const bool predicted = p >= 0 && s.mask[idx(p)];
        std::int64_t pred = predicted ? s.q[idx(p)] : 0;
        const int base = kPlanarBase[idx(k)];
        if (base >= 0 && s.mask[idx(base)] && s.mask[idx(kPartner[idx(k)])] &&
            s.mask[idx(kPartner[idx(base)])]) {
            pred = s.q[idx(base)] + s.q[idx(kPartner[idx(k)])] - s.q[idx(kPartner[idx(base)])];
        }
        std::int64_t d = s.q[idx(k)] - pred;
        code_signed(io, m.intra_zero[predicted ? 1 : 0], m.intra_mag[predicted ? 1 : 0], d);
        if constexpr (Io::kDecoding) {
            if (d > kMaxResidual || d < -kMaxResidual) {
                corrupt("intra value of FAP " + std::to_string(k + 1) + " out of range");
            }
            s.q[idx(k)] = pred + d;
            check_value<Io>(s.q[idx(k)], k, s.fap_quant);
        }
    }
}

template <class Io>
void code_predicted_values(Io& io, CodingState& st, Symbols& s) {
    Models& m = st.models;
    std::array<int, kNumFaps> coded{};
    int n_coded = 0;
    std::array<std::int64_t, kNumFaps> err{};  // prediction error of each coded FAP
    std::array<bool, kNumFaps> dzero{};        // and whether its difference was zero
    for (int k = kFirstLowLevel; k < kNumFaps; ++k) {
        if (!s.mask[idx(k)]) {
            continue;
        }
        const std::int64_t pred = st.mask[idx(k)] ? st.q[idx(k)] : 0;
        int best = -1;
        int best_ratio = 0;  // 0: +1, else index + 1 into kRatios
        std::int64_t best_cost = st.cost_alone[idx(k)];
        const auto& row = st.cost_pair[idx(k)];
        for (int i = 0; i < n_coded; ++i) {
            const int j = coded[idx(i)];
            // The anatomical partner wins ties, so it is used from the first predicted frame on.
            const bool anatomical = j == kPartner[idx(k)];
            const std::int64_t c = row[idx(j)] + (anatomical ? 0 : kPartnerBias);
            if (c < best_cost || (anatomical && c == best_cost)) {
                best_cost = c;
                best = j;
                best_ratio = 0;
            }
            for (int r = 0; r < kNumRatios; ++r) {
                const std::int64_t cn = st.cost_scaled[idx(r)][idx(k)][idx(j)] + kScaledBias;
                if (cn < best_cost) {
                    best_cost = cn;
                    best = j;
                    best_ratio = r + 1;
                }
            }
        }
        const std::int64_t pair_guess = best < 0          ? 0
                                        : best_ratio == 0 ? err[idx(best)]
                                                          : scaled(err[idx(best)], best_ratio - 1);
        std::int64_t guess = pair_guess;
        if (st.cost_vel[idx(k)] < best_cost) {
            guess = st.last_err[idx(k)];
        }
        std::int64_t d = s.q[idx(k)] - pred - guess;
        // Whether the FAP whose error is the guess left a zero difference this frame.
        const int src_ctx = best < 0 || guess != pair_guess ? 0 : dzero[idx(best)] ? 1 : 2;
        if (code_nonzero(io, m.p_zero[idx(k)][idx(st.last_zero[idx(k)] + 2 * src_ctx)], d)) {
            const int sign_ctx = st.last_sign[idx(k)] + 3 * sign_class(guess);
            code_signed_rest(io, m.p_mag[st.last_size[idx(k)]], m.p_sign[idx(sign_ctx)], d);
        }
        if constexpr (Io::kDecoding) {
            if (d > kMaxResidual || d < -kMaxResidual) {
                corrupt("difference of FAP " + std::to_string(k + 1) + " out of range");
            }
            s.q[idx(k)] = pred + guess + d;
            check_value<Io>(s.q[idx(k)], k, s.fap_quant);
        }
        const std::int64_t e = s.q[idx(k)] - pred;
        st.cost_alone[idx(k)] += e < 0 ? -e : e;
        const std::int64_t dv = e - st.last_err[idx(k)];
        st.cost_vel[idx(k)] += dv < 0 ? -dv : dv;
        // A FAP that reappears jumps from 0: that is no velocity.
        st.last_err[idx(k)] = st.mask[idx(k)] ? e : 0;
        auto& row_w = st.cost_pair[idx(k)];
        for (int i = 0; i < n_coded; ++i) {
            const int j = coded[idx(i)];
            const std::int64_t diff = e - err[idx(j)];
            row_w[idx(j)] += diff < 0 ? -diff : diff;
            for (int r = 0; r < kNumRatios; ++r) {
                const std::int64_t dr = e - scaled(err[idx(j)], r);
                st.cost_scaled[idx(r)][idx(k)][idx(j)] += dr < 0 ? -dr : dr;
            }
        }
        err[idx(k)] = e;
        dzero[idx(k)] = d == 0;
        coded[idx(n_coded++)] = k;
        st.last_zero[idx(k)] = d == 0 ? 1 : 0;
        st.last_sign[idx(k)] = static_cast<std::uint8_t>(sign_class(d));
        const std::uint64_t size = magnitude(d);
        st.last_size[idx(k)] = size <= 1 ? 0 : size <= 8 ? 1 : 2;
    }
    for (int k = kFirstLowLevel; k < kNumFaps; ++k) {
        if (!s.mask[idx(k)]) {
            st.last_err[idx(k)] = 0;
        }
    }
}

// Intra frames are evidence too: FAPs with equal non-zero values (mirrored or coupled by the
// animation) probably move together, so their pairing starts as cheap as the anatomical one.
void seed_partners(CodingState& st, const Symbols& s) {
    for (int k = kFirstLowLevel; k < kNumFaps; ++k) {
        if (!s.mask[idx(k)] || s.q[idx(k)] == 0) {
            continue;
        }
        // A pairing seeded this way beats the anatomical partner unless that one is equal too.
        const int pk = kPartner[idx(k)];
        const bool partner_equal = pk >= 0 && s.mask[idx(pk)] && s.q[idx(pk)] == s.q[idx(k)];
        for (int j = kFirstLowLevel; j < k; ++j) {
            if (s.mask[idx(j)] && s.q[idx(j)] == s.q[idx(k)] && j != pk) {
                st.cost_pair[idx(k)][idx(j)] = -kPartnerBias - (partner_equal ? 0 : 1);
                st.cost_alone[idx(k)] = 1;
            }
        }
    }
}

template <class Io>
void code_high_level(Io& io, CodingState& st, Symbols& s) {
    Models& m = st.models;
    const bool intra = s.intra;
    if (s.mask[0]) {
        const Viseme ref = (!intra && st.mask[0]) ? st.viseme : Viseme{};
        code_field(io, m, intra, 0, ref.select1, s.viseme.select1);
        code_field(io, m, intra, 1, ref.select2, s.viseme.select2);
        code_field(io, m, intra, 2, ref.blend, s.viseme.blend);
        code_flag(io, m, 0, s.viseme.def);
    }
    if (s.mask[1]) {
        const Expression ref = (!intra && st.mask[1]) ? st.expression : Expression{};
        code_field(io, m, intra, 3, ref.select1, s.expression.select1);
        code_field(io, m, intra, 4, ref.intensity1, s.expression.intensity1);
        code_field(io, m, intra, 5, ref.select2, s.expression.select2);
        code_field(io, m, intra, 6, ref.intensity2, s.expression.intensity2);
        code_flag(io, m, 1, s.expression.init_face);
        code_flag(io, m, 2, s.expression.def);
    }
}

template <class Io>
void code_packet(Io& io, CodingState& st, Symbols& s) {
    io.fixed(s.intra, kIntraP1);
    Models& m = st.models;
    std::int64_t interval = 0;
    if (s.intra) {
        st.restart_models();
        std::uint64_t version = kPacketVersion;
        io.bits(version, 4);
        if constexpr (Io::kDecoding) {
            if (version != kPacketVersion) {
                corrupt("packet version " + std::to_string(version) + ", expected " +
                        std::to_string(kPacketVersion));
            }
        }
        auto quant = static_cast<std::uint64_t>(s.fap_quant);
        io.bits(quant, 5);
        s.fap_quant = static_cast<int>(quant);
        if constexpr (!Io::kDecoding) {
            interval =
                    st.have_reference
                            ? static_cast<std::int64_t>(static_cast<std::uint64_t>(s.timestamp_ns) -
                                                        static_cast<std::uint64_t>(st.timestamp_ns))
                            : st.interval_ns;  // the config's hint before the first frame
        }
        // Common frame intervals (25, 10, 30, 29.97, 24, 50, 60, 15 fps) cost 4 bits instead
        // of ~11; any other interval 1 bit more than before.
        const auto* common = std::find(kCommonIntervals.begin(), kCommonIntervals.end(), interval);
        bool is_common = common != kCommonIntervals.end();
        io.fixed(is_common, kCommonIntervalP1);
        if (is_common) {
            auto index = static_cast<std::uint64_t>(common - kCommonIntervals.begin());
            io.bits(index, 3);
            interval = kCommonIntervals[idx(static_cast<int>(index))];
        } else {
            code_decimal(io, m, interval);
        }
        // The frame number as its bit width (6 bits) and the bits below the leading one: about
        // half the bits of an Exp-Golomb code for the large numbers of a long live stream.
        std::uint64_t width = std::bit_width(s.frame_number);
        io.bits(width, 6);
        if constexpr (Io::kDecoding) {
            if (width > 32) {
                corrupt("frame number of " + std::to_string(width) + " bits, expected <= 32");
            }
        }
        std::uint64_t low = width == 0 ? 0 : s.frame_number - (std::uint64_t{1} << (width - 1));
        io.bits(low, width == 0 ? 0 : static_cast<int>(width) - 1);
        if constexpr (Io::kDecoding) {
            s.frame_number =
                    width == 0
                            ? 0U
                            : static_cast<std::uint32_t>((std::uint64_t{1} << (width - 1)) + low);
        }
        // Regular streams have timestamp = frame number x interval: code what differs from
        // that (mod 2^64, so any int64 round-trips), usually 0.
        const std::uint64_t regular =
                std::uint64_t{s.frame_number} * static_cast<std::uint64_t>(interval);
        auto residual =
                static_cast<std::int64_t>(static_cast<std::uint64_t>(s.timestamp_ns) - regular);
        code_decimal(io, m, residual);
        s.timestamp_ns = static_cast<std::int64_t>(regular + static_cast<std::uint64_t>(residual));
        for (int g = 0; g < kNumFapGroups; ++g) {
            code_group_mask(io, m, g, s.mask);
        }
        code_high_level(io, st, s);
        code_intra_values(io, st, s);
        seed_partners(st, s);
    } else {
        if constexpr (Io::kDecoding) {
            if (!st.have_reference) {
                throw InputError(
                        "FAP packet is a predicted frame but no intra frame came before it "
                        "(a late joiner must wait for an intra packet)");
            }
        }
        s.fap_quant = st.fap_quant;
        std::int64_t frame_step = static_cast<std::int32_t>(s.frame_number - st.frame_number - 1U);
        code_signed(io, m.frame_step_zero, m.frame_step_mag, frame_step);
        if constexpr (Io::kDecoding) {
            if (frame_step < std::numeric_limits<std::int32_t>::min() ||
                frame_step > std::numeric_limits<std::int32_t>::max()) {
                corrupt("frame number step beyond 32 bits");
            }
            s.frame_number = st.frame_number + 1U + static_cast<std::uint32_t>(frame_step);
        }
        // Second difference of the timestamps, modulo 2^64 so any int64 sequence round-trips.
        const std::uint64_t expected = static_cast<std::uint64_t>(st.timestamp_ns) +
                                       static_cast<std::uint64_t>(st.interval_ns);
        auto time_step =
                static_cast<std::int64_t>(static_cast<std::uint64_t>(s.timestamp_ns) - expected);
        code_signed(io, m.time_step_zero, m.time_step_mag, time_step);
        s.timestamp_ns =
                static_cast<std::int64_t>(expected + static_cast<std::uint64_t>(time_step));
        interval = static_cast<std::int64_t>(static_cast<std::uint64_t>(s.timestamp_ns) -
                                             static_cast<std::uint64_t>(st.timestamp_ns));

        bool mask_changed = s.mask != st.mask;
        io.bit(mask_changed, m.mask_changed);
        if (!mask_changed) {
            s.mask = st.mask;
        } else {
            for (int g = 0; g < kNumFapGroups; ++g) {
                const auto [first, last] = fap_group_range(g + 1);
                bool changed = false;
                for (int f = first; f <= last; ++f) {
                    changed = changed || s.mask[idx(f - 1)] != st.mask[idx(f - 1)];
                }
                io.bit(changed, m.group_changed[idx(g)]);
                if (changed) {
                    code_group_mask(io, m, g, s.mask);
                } else {
                    for (int f = first; f <= last; ++f) {
                        s.mask[idx(f - 1)] = st.mask[idx(f - 1)];
                    }
                }
            }
        }
        code_high_level(io, st, s);
        code_predicted_values(io, st, s);
    }

    st.have_reference = true;
    st.fap_quant = s.fap_quant;
    st.frame_number = s.frame_number;
    st.timestamp_ns = s.timestamp_ns;
    st.interval_ns = interval;
    st.mask = s.mask;
    st.q = s.q;
    st.viseme = s.mask[0] ? s.viseme : Viseme{};
    st.expression = s.mask[1] ? s.expression : Expression{};
}

// Nearest multiple of `step` (halves away from zero), kept inside int32 after dequantisation.
std::int64_t quantise(std::int32_t v, int step) {
    const std::int64_t s = step;
    const std::int64_t a = v < 0 ? -std::int64_t{v} : std::int64_t{v};
    std::int64_t q = (a + s / 2) / s;
    if (v < 0) {
        q = -q;
    }
    if (q * s > std::numeric_limits<std::int32_t>::max()) {
        --q;
    } else if (q * s < std::numeric_limits<std::int32_t>::min()) {
        ++q;
    }
    return q;
}

FapFrame to_frame(const Symbols& s) {
    FapFrame f;
    f.frame_number = s.frame_number;
    f.timestamp_ns = s.timestamp_ns;
    f.mask = s.mask;
    for (int k = kFirstLowLevel; k < kNumFaps; ++k) {
        if (s.mask[idx(k)]) {
            f.values[idx(k)] =
                    static_cast<std::int32_t>(s.q[idx(k)] * fap_step(k + 1, s.fap_quant));
        }
    }
    if (s.mask[0]) {
        f.viseme = s.viseme;
    }
    if (s.mask[1]) {
        f.expression = s.expression;
    }
    return f;
}

// ---------------------------------------------------------------------------------------------
// [SECTION] Little-endian stream header helpers

void put_u64(std::vector<std::uint8_t>& out, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) {
        out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    }
}

// LEB128: 7 bits a byte, low first; small header numbers take one or two bytes.
void put_varint(std::vector<std::uint8_t>& out, std::uint64_t v) {
    while (v >= 0x80) {
        out.push_back(static_cast<std::uint8_t>(v | 0x80U));
        v >>= 7;
    }
    out.push_back(static_cast<std::uint8_t>(v));
}

// fps as a varint of 2 x millihertz when that is exact (25 fps: 3 bytes), else 1 and the
// IEEE double (9+ bytes).
void put_fps(std::vector<std::uint8_t>& out, double fps) {
    const double mhz = fps * 1000.0;
    if (mhz >= 1 && mhz < 4e9 && std::floor(mhz) == mhz &&
        static_cast<double>(static_cast<std::uint64_t>(mhz)) / 1000.0 == fps) {
        put_varint(out, static_cast<std::uint64_t>(mhz) << 1);
    } else {
        put_varint(out, 1);
        put_u64(out, std::bit_cast<std::uint64_t>(fps));
    }
}

class Reader {
public:
    Reader(std::span<const std::uint8_t> bytes, const std::string& source)
        : bytes_(bytes), source_(source) {}

    std::uint64_t uint(int n, const char* what) {
        need(static_cast<std::size_t>(n), what);
        std::uint64_t v = 0;
        for (int i = 0; i < n; ++i) {
            v |= std::uint64_t{bytes_[pos_ + idx(i)]} << (8 * i);
        }
        pos_ += static_cast<std::size_t>(n);
        return v;
    }
    std::uint64_t varint(const char* what) {
        std::uint64_t v = 0;
        for (int shift = 0;; shift += 7) {
            if (shift > 63) {
                throw InputError(source_ + ": bad header: " + what + " at offset " +
                                 std::to_string(pos_) + " is a varint longer than 10 bytes");
            }
            const std::uint64_t b = uint(1, what);
            v |= (b & 0x7FU) << shift;
            if ((b & 0x80U) == 0) {
                return v;
            }
        }
    }
    std::string text(std::size_t n, const char* what) {
        need(n, what);
        std::string s(reinterpret_cast<const char*>(bytes_.data() + pos_), n);
        pos_ += n;
        return s;
    }
    void need(std::size_t n, const char* what) const {
        if (bytes_.size() - pos_ < n) {
            throw InputError(source_ + ": truncated header: " + what + " needs " +
                             std::to_string(n) + " bytes at offset " + std::to_string(pos_) +
                             ", the stream has " + std::to_string(bytes_.size()));
        }
    }
    [[nodiscard]] std::size_t pos() const { return pos_; }

private:
    std::span<const std::uint8_t> bytes_;
    const std::string& source_;
    std::size_t pos_ = 0;
};

struct Header {
    StreamInfo info;
    std::string version;
    std::string name;
};

Header read_header(std::span<const std::uint8_t> bytes, const std::string& source) {
    Reader r(bytes, source);
    Header h;
    r.need(kMagic.size(), "magic");
    if (!std::equal(kMagic.begin(), kMagic.end(), bytes.begin())) {
        throw InputError(source + ": not a FAP stream (expected the magic 'FAPC' at offset 0)");
    }
    (void)r.uint(4, "magic");
    h.info.format_version = static_cast<int>(r.uint(1, "version"));
    if (h.info.format_version != kStreamVersion) {
        throw InputError(source + ": FAP stream version " + std::to_string(h.info.format_version) +
                         " is not supported (expected " + std::to_string(kStreamVersion) + ")");
    }
    h.info.fap_quant = static_cast<int>(r.uint(1, "fap_quant"));
    if (h.info.fap_quant > kMaxFapQuant) {
        throw InputError(source + ": fap_quant " + std::to_string(h.info.fap_quant) +
                         " in the header, expected 0..31");
    }
    const std::uint64_t period = r.varint("intra period");
    if (period > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
        throw InputError(source + ": intra period " + std::to_string(period) + " too large");
    }
    h.info.intra_period = static_cast<int>(period);
    const std::uint64_t fps_code = r.varint("fps");
    h.info.fps = fps_code == 1 ? std::bit_cast<double>(r.uint(8, "fps"))
                               : static_cast<double>(fps_code >> 1) / 1000.0;
    if (fps_code != 1 && (fps_code & 1U) != 0) {
        throw InputError(source + ": bad fps code " + std::to_string(fps_code) + " in the header");
    }
    if (!std::isfinite(h.info.fps) || h.info.fps <= 0) {
        throw InputError(source + ": fps " + std::to_string(h.info.fps) +
                         " in the header, expected a positive number");
    }
    const std::uint64_t count = r.varint("frame count");
    if (count > std::numeric_limits<std::uint32_t>::max()) {
        throw InputError(source + ": frame count " + std::to_string(count) + " too large");
    }
    h.info.frame_count = static_cast<std::uint32_t>(count);
    const std::uint64_t version_len = r.varint("version length");
    if (version_len > 255) {
        throw InputError(source + ": version text of " + std::to_string(version_len) +
                         " bytes in the header, expected at most 255");
    }
    h.version = r.text(static_cast<std::size_t>(version_len), "version text");
    const std::uint64_t name_len = r.varint("name length");
    if (name_len > 65535) {
        throw InputError(source + ": name of " + std::to_string(name_len) +
                         " bytes in the header, expected at most 65535");
    }
    h.name = r.text(static_cast<std::size_t>(name_len), "name");
    h.info.header_bytes = r.pos();
    return h;
}

}  // namespace

// -------------------------------------------------------------------------------------------------
// [SECTION] Public API

int fap_step(int fap, int fap_quant) {
    FAP_REQUIRE(fap >= 1 && fap <= kNumFaps, "fap=" << fap << " must be in 1..68");
    FAP_REQUIRE(fap_quant >= 0 && fap_quant <= kMaxFapQuant,
                "fap_quant=" << fap_quant << " must be in 0..31");
    return fap_quant == 0 ? 1 : fap_info(fap).quant_step * fap_quant;
}

struct FapEncoder::State {
    CodecConfig config;
    CodingState coding;
    FapFrame reconstruction;
    int since_intra = 0;
    bool force_intra = true;
};

FapEncoder::FapEncoder(CodecConfig config) : state_(std::make_unique<State>()) {
    FAP_REQUIRE(config.fap_quant >= 0 && config.fap_quant <= kMaxFapQuant,
                "CodecConfig::fap_quant=" << config.fap_quant << " must be in 0..31");
    FAP_REQUIRE(config.intra_period >= 0,
                "CodecConfig::intra_period=" << config.intra_period << " must be >= 0");
    FAP_REQUIRE(config.frame_interval_ns >= 0,
                "CodecConfig::frame_interval_ns=" << config.frame_interval_ns << " must be >= 0");
    state_->config = config;
    state_->coding.interval_ns = config.frame_interval_ns;
}
FapEncoder::~FapEncoder() = default;
FapEncoder::FapEncoder(FapEncoder&&) noexcept = default;
FapEncoder& FapEncoder::operator=(FapEncoder&&) noexcept = default;

std::vector<std::uint8_t> FapEncoder::encode(const FapFrame& frame) {
    State& st = *state_;
    Symbols s;
    s.intra = st.force_intra ||
              (st.config.intra_period > 0 && st.since_intra >= st.config.intra_period);
    s.fap_quant = st.config.fap_quant;
    s.frame_number = frame.frame_number;
    s.timestamp_ns = frame.timestamp_ns;
    s.mask = frame.mask;
    if (s.mask[0]) {
        s.viseme = frame.viseme;
    }
    if (s.mask[1]) {
        s.expression = frame.expression;
    }
    for (int k = kFirstLowLevel; k < kNumFaps; ++k) {
        if (s.mask[idx(k)]) {
            s.q[idx(k)] = quantise(frame.values[idx(k)], fap_step(k + 1, s.fap_quant));
        }
    }
    EncodeIo io;
    code_packet(io, st.coding, s);
    st.reconstruction = to_frame(s);
    st.since_intra = s.intra ? 1 : st.since_intra + 1;
    st.force_intra = false;
    return io.finish();
}

void FapEncoder::force_intra() { state_->force_intra = true; }
const FapFrame& FapEncoder::last_reconstruction() const { return state_->reconstruction; }
const CodecConfig& FapEncoder::config() const { return state_->config; }

struct FapDecoder::State {
    CodingState coding;
};

FapDecoder::FapDecoder() : state_(std::make_unique<State>()) {}
FapDecoder::~FapDecoder() = default;
FapDecoder::FapDecoder(FapDecoder&&) noexcept = default;
FapDecoder& FapDecoder::operator=(FapDecoder&&) noexcept = default;

FapFrame FapDecoder::decode_prefix(std::span<const std::uint8_t> bytes, std::size_t& consumed) {
    CodingState& st = state_->coding;
    Symbols s;
    DecodeIo io(bytes);
    try {
        code_packet(io, st, s);
    } catch (const InputError&) {
        st.have_reference = false;
        throw;
    }
    consumed = io.finish();
    if (consumed > bytes.size()) {
        st.have_reference = false;
        throw InputError("truncated FAP packet: the frame needs " + std::to_string(consumed) +
                         " bytes, only " + std::to_string(bytes.size()) + " are there");
    }
    return to_frame(s);
}

FapFrame FapDecoder::decode(std::span<const std::uint8_t> packet) {
    std::size_t consumed = 0;
    FapFrame f = decode_prefix(packet, consumed);
    if (consumed != packet.size()) {
        state_->coding.have_reference = false;
        throw InputError("corrupt FAP packet: the frame ends after " + std::to_string(consumed) +
                         " bytes but the packet has " + std::to_string(packet.size()));
    }
    return f;
}

bool FapDecoder::has_reference() const { return state_->coding.have_reference; }
int FapDecoder::fap_quant() const { return state_->coding.fap_quant; }
void FapDecoder::reset() { state_->coding.have_reference = false; }

bool FapDecoder::is_intra_packet(std::span<const std::uint8_t> packet) {
    if (packet.empty()) {
        return false;
    }
    BinaryDecoder dec(packet);
    return dec.decode(kIntraP1);
}

std::vector<std::uint8_t> encode_animation(const FapAnimation& anim, CodecConfig config) {
    FAP_REQUIRE(anim.frames.size() <= std::numeric_limits<std::uint32_t>::max(),
                "an animation of " << anim.frames.size() << " frames is too long for one stream");
    FAP_REQUIRE(anim.version.size() <= 255,
                "version text of " << anim.version.size() << " bytes (max 255)");
    FAP_REQUIRE(anim.name.size() <= 65535, "name of " << anim.name.size() << " bytes (max 65535)");
    if (config.frame_interval_ns == 0 && std::isfinite(anim.fps) && anim.fps >= 1e-3) {
        config.frame_interval_ns = std::llround(1e9 / anim.fps);
    }
    FapEncoder enc(config);
    std::vector<std::uint8_t> out(kMagic.begin(), kMagic.end());
    out.push_back(static_cast<std::uint8_t>(kStreamVersion));
    out.push_back(static_cast<std::uint8_t>(config.fap_quant));
    put_varint(out, static_cast<std::uint64_t>(config.intra_period));
    put_fps(out, anim.fps);
    put_varint(out, anim.frames.size());
    put_varint(out, anim.version.size());
    out.insert(out.end(), anim.version.begin(), anim.version.end());
    put_varint(out, anim.name.size());
    out.insert(out.end(), anim.name.begin(), anim.name.end());
    for (const FapFrame& f : anim.frames) {
        const std::vector<std::uint8_t> packet = enc.encode(f);
        out.insert(out.end(), packet.begin(), packet.end());
    }
    return out;
}

StreamInfo read_stream_info(std::span<const std::uint8_t> bytes, const std::string& source) {
    return read_header(bytes, source).info;
}

FapAnimation decode_animation(std::span<const std::uint8_t> bytes, const std::string& source) {
    const Header h = read_header(bytes, source);
    FapAnimation anim;
    anim.version = h.version;
    anim.name = h.name;
    anim.fps = h.info.fps;
    std::size_t pos = h.info.header_bytes;
    // Every packet has at least one byte, so the count cannot ask for more than that.
    anim.frames.reserve(std::min<std::size_t>(h.info.frame_count, bytes.size() - pos));
    FapDecoder dec;
    for (std::uint32_t i = 0; i < h.info.frame_count; ++i) {
        if (pos >= bytes.size()) {
            throw InputError(source + ": truncated: the header announces " +
                             std::to_string(h.info.frame_count) +
                             " frames, the stream ends after " + std::to_string(i));
        }
        std::size_t consumed = 0;
        try {
            anim.frames.push_back(dec.decode_prefix(bytes.subspan(pos), consumed));
        } catch (const InputError& e) {
            throw InputError(source + ": frame " + std::to_string(i) + " (byte " +
                             std::to_string(pos) + "): " + e.what());
        }
        // The header's quant is what the stream claims (and what a re-encoder uses); a packet
        // at another quant is a damaged or spliced stream.
        if (dec.fap_quant() != h.info.fap_quant) {
            throw InputError(source + ": frame " + std::to_string(i) + " (byte " +
                             std::to_string(pos) + "): packet fap_quant " +
                             std::to_string(dec.fap_quant()) + ", the header says " +
                             std::to_string(h.info.fap_quant));
        }
        pos += consumed;
    }
    if (pos != bytes.size()) {
        throw InputError(source + ": " + std::to_string(bytes.size() - pos) +
                         " trailing bytes after the last of " + std::to_string(h.info.frame_count) +
                         " frames");
    }
    return anim;
}

}  // namespace fap
