// SPDX-License-Identifier: MIT
// Viseme and expression tables: the player's choice of low-level FAPs for FAP 1 and FAP 2.
#include "player/expression_tables.hpp"

#include <stdexcept>

namespace player {
namespace {

// Values are in FAP units (MNS/MW/ENS/IRISD/ES per the FAP table), hand-tuned on the default
// head after the descriptions in ISO/IEC 14496-2 Annex C: inner (2.x) and outer (8.x) lip points
// move together, the jaw opens with the vowels.
using E = FapVector::Entry;

// FAP numbers used below, for readability.
enum : std::uint8_t {
    kJaw = 3,
    kTMid = 4,
    kBMid = 5,
    kStretchL = 6,
    kStretchR = 7,
    kTLm = 8,
    kTRm = 9,
    kBLm = 10,
    kBRm = 11,
    kRaiseL = 12,
    kRaiseR = 13,
    kPushB = 16,
    kPushT = 17,
    kChin = 18,
    kCloseTL = 19,
    kCloseTR = 20,
    kCloseBL = 21,
    kCloseBR = 22,
    kBrowIL = 31,
    kBrowIR = 32,
    kBrowML = 33,
    kBrowMR = 34,
    kBrowOL = 35,
    kBrowOR = 36,
    kSqueezeL = 37,
    kSqueezeR = 38,
    kLiftL = 41,
    kLiftR = 42,
    kTongueUp = 44,
    kTongueThrust = 45,
    kTMidO = 51,
    kBMidO = 52,
    kStretchLO = 53,
    kStretchRO = 54,
    kTLmO = 55,
    kTRmO = 56,
    kBLmO = 57,
    kBRmO = 58,
    kRaiseLO = 59,
    kRaiseRO = 60,
    kNoseL = 61,
    kNoseR = 62,
    kNoseUp = 63,
};

constexpr FapVector lips(std::int16_t jaw, std::int16_t top, std::int16_t bottom,
                         std::int16_t stretch, std::int16_t corner, std::int16_t push,
                         std::int16_t tongue_up = 0) {
    // top > 0 lowers the upper lip, bottom > 0 raises the lower lip (as FAPs 4/5).
    FapVector v;
    v.entries = {E{kJaw, jaw},
                 E{kTMid, top},
                 E{kTLm, static_cast<std::int16_t>(top * 4 / 5)},
                 E{kTRm, static_cast<std::int16_t>(top * 4 / 5)},
                 E{kTMidO, top},
                 E{kTLmO, static_cast<std::int16_t>(top * 4 / 5)},
                 E{kTRmO, static_cast<std::int16_t>(top * 4 / 5)},
                 E{kBMid, bottom},
                 E{kBLm, static_cast<std::int16_t>(bottom * 4 / 5)},
                 E{kBRm, static_cast<std::int16_t>(bottom * 4 / 5)},
                 E{kBMidO, bottom},
                 E{kBLmO, static_cast<std::int16_t>(bottom * 4 / 5)},
                 E{kBRmO, static_cast<std::int16_t>(bottom * 4 / 5)},
                 E{kStretchL, stretch},
                 E{kStretchR, stretch},
                 E{kStretchLO, stretch},
                 E{kStretchRO, stretch},
                 E{kRaiseL, corner},
                 E{kRaiseR, corner},
                 E{kRaiseLO, corner},
                 E{kRaiseRO, corner},
                 E{kPushB, push},
                 E{kPushT, push},
                 E{kTongueUp, tongue_up}};
    return v;
}

// 0 none, 1 PP, 2 FF, 3 TH, 4 DD, 5 kk, 6 CH, 7 SS, 8 nn, 9 RR, 10 aa, 11 E, 12 ih, 13 oh, 14 ou
const std::array<FapVector, fap::kNumVisemes> kVisemes = {
        FapVector{},
        lips(0, 60, 80, -20, 0, 40),         // PP: lips pressed together
        lips(60, -40, 300, 0, 0, -60),       // FF: lower lip tucked under the upper teeth
        lips(120, -60, -60, 30, 0, 0, 200),  // TH: tongue tip between the teeth
        lips(100, -40, -80, 40, 0, 0, 250),  // DD: tongue to the ridge
        lips(150, -40, -100, 30, 0, 0),      // kk
        lips(110, -80, -120, -120, 0, 160),  // CH: rounded, protruded
        lips(60, -40, -60, 80, 20, 0, 120),  // SS: teeth nearly closed, lips spread
        lips(100, -30, -70, 40, 0, 0, 260),  // nn
        lips(90, -60, -100, -80, 0, 120),    // RR
        lips(420, -80, -200, 40, 0, 0),      // aa: jaw wide open
        lips(260, -60, -160, 120, 20, 0),    // E
        lips(150, -40, -100, 160, 30, 0),    // ih: spread
        lips(320, -70, -180, -160, 0, 140),  // oh: rounded
        lips(160, -50, -120, -220, 0, 220),  // ou: small rounded opening
};

FapVector expr(std::initializer_list<E> list) {
    FapVector v;
    std::size_t i = 0;
    for (const E& e : list) {
        v.entries[i++] = e;
    }
    return v;
}

// 0 neutral, 1 joy, 2 sadness, 3 anger, 4 fear, 5 disgust, 6 surprise
const std::array<FapVector, fap::kNumExpressions> kExpressions = {
        FapVector{},
        expr({{kJaw, 120},
              {kBMid, -100},
              {kTMid, -60},
              {kStretchL, 180},
              {kStretchR, 180},
              {kStretchLO, 180},
              {kStretchRO, 180},
              {kRaiseL, 220},
              {kRaiseR, 220},
              {kRaiseLO, 220},
              {kRaiseRO, 220},
              {kLiftL, 200},
              {kLiftR, 200},
              {kCloseBL, 200},
              {kCloseBR, 200},
              {kBrowOL, 40},
              {kBrowOR, 40}}),
        expr({{kBrowIL, 220},
              {kBrowIR, 220},
              {kBrowML, 40},
              {kBrowMR, 40},
              {kBrowOL, -120},
              {kBrowOR, -120},
              {kCloseTL, 250},
              {kCloseTR, 250},
              {kRaiseL, -160},
              {kRaiseR, -160},
              {kRaiseLO, -160},
              {kRaiseRO, -160},
              {kChin, 80},
              {kBMid, 40}}),
        expr({{kBrowIL, -220},
              {kBrowIR, -220},
              {kBrowML, -120},
              {kBrowMR, -120},
              {kSqueezeL, 120},
              {kSqueezeR, 120},
              {kCloseTL, -150},
              {kCloseTR, -150},
              {kCloseBL, 150},
              {kCloseBR, 150},
              {kTMid, 60},
              {kBMid, 80},
              {kStretchL, -40},
              {kStretchR, -40},
              {kNoseL, 60},
              {kNoseR, 60}}),
        expr({{kBrowIL, 260},
              {kBrowIR, 260},
              {kBrowML, 180},
              {kBrowMR, 180},
              {kBrowOL, 80},
              {kBrowOR, 80},
              {kSqueezeL, 100},
              {kSqueezeR, 100},
              {kCloseTL, -250},
              {kCloseTR, -250},
              {kJaw, 140},
              {kBMid, -80},
              {kStretchL, 140},
              {kStretchR, 140},
              {kStretchLO, 140},
              {kStretchRO, 140}}),
        expr({{kBrowIL, -100},
              {kBrowIR, -100},
              {kCloseBL, 200},
              {kCloseBR, 200},
              {kTMid, -180},
              {kTMidO, -180},
              {kTLm, -220},
              {kTLmO, -220},
              {kTRm, -120},
              {kTRmO, -120},
              {kNoseUp, 120},
              {kNoseL, 80},
              {kNoseR, 80},
              {kRaiseL, -60},
              {kRaiseR, -60}}),
        expr({{kBrowIL, 320},
              {kBrowIR, 320},
              {kBrowML, 340},
              {kBrowMR, 340},
              {kBrowOL, 280},
              {kBrowOR, 280},
              {kCloseTL, -300},
              {kCloseTR, -300},
              {kJaw, 380},
              {kBMid, -120},
              {kTMid, -60},
              {kStretchL, -60},
              {kStretchR, -60}}),
};

void add_scaled(const FapVector& v, double scale, std::array<double, fap::kNumFaps + 1>& out) {
    for (const auto& e : v.entries) {
        if (e.fap == 0) {
            break;
        }
        out[e.fap] += scale * e.value;
    }
}

}  // namespace

const FapVector& viseme_faps(int select) {
    if (select < 0 || select >= fap::kNumVisemes) {
        throw std::out_of_range("viseme select must be in 0..14, got " + std::to_string(select));
    }
    return kVisemes[static_cast<std::size_t>(select)];
}

const FapVector& expression_faps(int select) {
    if (select < 0 || select >= fap::kNumExpressions) {
        throw std::out_of_range("expression select must be in 0..6, got " + std::to_string(select));
    }
    return kExpressions[static_cast<std::size_t>(select)];
}

void add_high_level_faps(const fap::FapFrame& frame,
                         std::array<double, fap::kNumFaps + 1>& values) {
    if (frame.has(1)) {
        const auto& v = frame.viseme;
        const double blend = std::min<int>(v.blend, 63) / 63.0;
        if (v.select1 < fap::kNumVisemes) {
            add_scaled(kVisemes[v.select1], blend, values);
        }
        if (v.select2 < fap::kNumVisemes) {
            add_scaled(kVisemes[v.select2], 1.0 - blend, values);
        }
    }
    if (frame.has(2)) {
        const auto& e = frame.expression;
        if (e.select1 < fap::kNumExpressions) {
            add_scaled(kExpressions[e.select1], std::min<int>(e.intensity1, 63) / 63.0, values);
        }
        if (e.select2 < fap::kNumExpressions) {
            add_scaled(kExpressions[e.select2], std::min<int>(e.intensity2, 63) / 63.0, values);
        }
    }
}

}  // namespace player
