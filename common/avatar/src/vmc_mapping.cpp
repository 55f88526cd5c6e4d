// SPDX-License-Identifier: MIT
// The FAP -> ARKit table (each row a FAP direction scaled to the value where the shape is full),
// the VRM presets built on it and on FAP 1 / FAP 2, and the inverse of the rows that have one.
#include "fap/avatar/vmc_mapping.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <stdexcept>

#include "fap/fap_table.hpp"

namespace fap::avatar {
namespace {

// ARKit's 52 in Apple's group order (ARFaceAnchor.BlendShapeLocation), UpperCamelCase as Unity's
// ARKitBlendShapeLocation and perfect-sync VMC senders spell them.
constexpr std::array<std::string_view, 52> kArkit{
        "EyeBlinkLeft",      "EyeLookDownLeft",    "EyeLookInLeft",
        "EyeLookOutLeft",    "EyeLookUpLeft",      "EyeSquintLeft",
        "EyeWideLeft",       "EyeBlinkRight",      "EyeLookDownRight",
        "EyeLookInRight",    "EyeLookOutRight",    "EyeLookUpRight",
        "EyeSquintRight",    "EyeWideRight",       "JawForward",
        "JawLeft",           "JawRight",           "JawOpen",
        "MouthClose",        "MouthFunnel",        "MouthPucker",
        "MouthLeft",         "MouthRight",         "MouthSmileLeft",
        "MouthSmileRight",   "MouthFrownLeft",     "MouthFrownRight",
        "MouthDimpleLeft",   "MouthDimpleRight",   "MouthStretchLeft",
        "MouthStretchRight", "MouthRollLower",     "MouthRollUpper",
        "MouthShrugLower",   "MouthShrugUpper",    "MouthPressLeft",
        "MouthPressRight",   "MouthLowerDownLeft", "MouthLowerDownRight",
        "MouthUpperUpLeft",  "MouthUpperUpRight",  "BrowDownLeft",
        "BrowDownRight",     "BrowInnerUp",        "BrowOuterUpLeft",
        "BrowOuterUpRight",  "CheekPuff",          "CheekSquintLeft",
        "CheekSquintRight",  "NoseSneerLeft",      "NoseSneerRight",
        "TongueOut"};

constexpr std::array<std::string_view, 16> kVrm0{
        "A",   "I",     "U",      "E",   "O",      "Blink",    "Blink_L",  "Blink_R",
        "Joy", "Angry", "Sorrow", "Fun", "LookUp", "LookDown", "LookLeft", "LookRight"};
constexpr std::array<std::string_view, 17> kVrm1{
        "aa",        "ih",         "ou",       "ee",       "oh",       "blink",
        "blinkLeft", "blinkRight", "happy",    "angry",    "sad",      "relaxed",
        "surprised", "lookUp",     "lookDown", "lookLeft", "lookRight"};

// Index of an ARKit name in kArkit (compile time).
constexpr std::size_t ix(std::string_view name) {
    for (std::size_t i = 0; i < kArkit.size(); ++i) {
        if (kArkit[i] == name) {
            return i;
        }
    }
    return kArkit.size();  // not a name: a compile error where it is used as an index
}

double pos(double v) { return v > 0 ? v : 0; }
double unit(double v) { return std::clamp(v, 0.0, 1.0); }
// Where a FAP's shape is full: the Greta AU editor's slider end, the decoder's default I-range
// (mpeg4-fba.md §5), the extreme an animator gives that FAP; except where that is beyond what a
// face does (the built-in head tears or a part leaves the face: docs/avatar-interop.md), a
// distance a face reaches, in the FAP's own unit.
double full(int fap) {
    switch (fap) {
        case 6:
        case 7:
        case 53:
        case 54:  // lip corners outward: 0.3 MW0 each, a wide grin
            return 300;
        case 10:
        case 11:
        case 57:
        case 58:  // lower lip down: 0.6 MNS0 (I-range 1860)
            return 600;
        case 15:  // jaw sideways: 0.2 MW0, about a centimetre (I-range 1080)
            return 200;
        case 31:
        case 32:
        case 33:
        case 34:
        case 35:
        case 36:  // brows: 0.4 ENS0 (I-range 900)
            return 400;
        case 39:
        case 40:  // cheeks outward: 0.2 ES0 each (I-range 900)
            return 200;
        default:
            return fap_info(fap).i_range;
    }
}
// Lip corners inward (pucker, funnel): 0.2 MW0 each, the mouth 40 % narrower.
constexpr double kCornersIn = 200;

// The lip corner's vertical FAP: the inner corner (12 / 13) when sent, else the outer (59 / 60).
double corner_up(const FapFrame& f, bool left) {
    const int inner = left ? 12 : 13, outer = left ? 59 : 60;
    return f.has(inner) || !f.has(outer) ? f.value(inner) : f.value(outer);
}

using Arkit = std::array<double, 52>;

Arkit arkit_values(const FapFrame& f) {
    const auto v = [&](int fap) { return static_cast<double>(f.value(fap)); };
    Arkit a{};
    for (int side = 0; side < 2; ++side) {
        const bool left = side == 0;
        const int close_t = left ? 19 : 20, close_b = left ? 21 : 22;
        const int yaw = left ? 23 : 24, pitch = left ? 25 : 26;
        const std::size_t o = left ? 0 : 7;  // the right eye's rows follow the left's
        // EyeBlink: the lids' closure; a lower lid below neutral opens no eye in ARKit's sense.
        a[o + 0] = (v(close_t) + pos(v(close_b))) / kEyelidClosed;
        a[o + 1] = pos(v(pitch)) / kEyeLookFull;  // EyeLookDown: +pitch is down
        // +yaw turns both eyes to the face's left: out for the left eye, in for the right.
        a[o + 2] = pos(left ? -v(yaw) : v(yaw)) / kEyeLookFull;  // EyeLookIn
        a[o + 3] = pos(left ? v(yaw) : -v(yaw)) / kEyeLookFull;  // EyeLookOut
        a[o + 4] = pos(-v(pitch)) / kEyeLookFull;                // EyeLookUp
        a[o + 5] = pos(v(close_b)) / full(close_b);              // EyeSquint: lower lid up
        a[o + 6] = pos(-v(close_t)) / kEyelidWide;               // EyeWide: upper lid up
    }
    a[ix("JawForward")] = pos(v(14)) / full(14);
    a[ix("JawLeft")] = pos(-v(15)) / full(15);  // +shift_jaw is to the face's right
    a[ix("JawRight")] = pos(v(15)) / full(15);
    a[ix("JawOpen")] = pos(v(3)) / full(3);
    // Jaw open while the inner lips stay together: the gap is -(FAP4 + FAP5), the jaw's drop FAP3.
    a[ix("MouthClose")] = std::min(a[ix("JawOpen")], pos(v(3) + v(4) + v(5)) / full(3));
    // Inner corners: +6 / +7 move each outward. Their mean is the width change, half their
    // difference the shift to the face's left.
    const double narrow = pos(-(v(6) + v(7)) / 2) / kCornersIn;
    const double shift = (v(6) - v(7)) / 2;
    const double apart = unit(pos(-(v(4) + v(5))) / 512);  // half a MNS0 apart is open
    a[ix("MouthFunnel")] = narrow * apart;
    a[ix("MouthPucker")] = narrow * (1 - apart);
    a[ix("MouthLeft")] = pos(shift) / full(6);
    a[ix("MouthRight")] = pos(-shift) / full(6);
    a[ix("MouthSmileLeft")] = pos(corner_up(f, true)) / full(12);
    a[ix("MouthSmileRight")] = pos(corner_up(f, false)) / full(13);
    a[ix("MouthFrownLeft")] = pos(-corner_up(f, true)) / full(12);
    a[ix("MouthFrownRight")] = pos(-corner_up(f, false)) / full(13);
    // MouthDimple*: the corners pulled back, a depth no FAP moves: always 0.
    a[ix("MouthStretchLeft")] = pos(v(6)) / full(6);
    a[ix("MouthStretchRight")] = pos(v(7)) / full(7);
    a[ix("MouthRollLower")] = pos(-v(16)) / full(16);  // lip pulled in
    a[ix("MouthRollUpper")] = pos(-v(17)) / full(17);
    a[ix("MouthShrugLower")] = pos(v(16)) / full(16);  // lip pushed out
    a[ix("MouthShrugUpper")] = pos(v(17)) / full(17);
    // Both inner lips at one side moving toward each other (+8 down, +10 up): pressed.
    a[ix("MouthPressLeft")] = std::min(pos(v(8)), pos(v(10))) / full(8);
    a[ix("MouthPressRight")] = std::min(pos(v(9)), pos(v(11))) / full(9);
    a[ix("MouthLowerDownLeft")] = pos(-v(10)) / full(10);
    a[ix("MouthLowerDownRight")] = pos(-v(11)) / full(11);
    a[ix("MouthUpperUpLeft")] = pos(-v(8)) / full(8);
    a[ix("MouthUpperUpRight")] = pos(-v(9)) / full(9);
    a[ix("BrowDownLeft")] = pos(-(v(31) + v(33) + v(35)) / 3) / full(33);
    a[ix("BrowDownRight")] = pos(-(v(32) + v(34) + v(36)) / 3) / full(34);
    a[ix("BrowInnerUp")] = pos((v(31) + v(32)) / 2) / full(31);
    a[ix("BrowOuterUpLeft")] = pos(v(35)) / full(35);
    a[ix("BrowOuterUpRight")] = pos(v(36)) / full(36);
    a[ix("CheekPuff")] = pos((v(39) + v(40)) / 2) / full(39);
    a[ix("CheekSquintLeft")] = pos(v(41)) / full(41);
    a[ix("CheekSquintRight")] = pos(v(42)) / full(42);
    a[ix("NoseSneerLeft")] = std::max(pos(v(61)) / full(61), pos(v(63)) / full(63));
    a[ix("NoseSneerRight")] = std::max(pos(v(62)) / full(62), pos(v(63)) / full(63));
    a[ix("TongueOut")] = pos(v(45)) / full(45);
    for (double& x : a) {
        x = unit(x);
    }
    return a;
}

// FAP 1: the weight of each viseme (select1 b/63, select2 1 - b/63).
std::array<double, kNumVisemes> viseme_weights(const FapFrame& f) {
    std::array<double, kNumVisemes> w{};
    if (f.has(1)) {
        const double b = std::clamp(f.viseme.blend / 63.0, 0.0, 1.0);
        w[std::min<std::size_t>(f.viseme.select1, kNumVisemes - 1)] += b;
        w[std::min<std::size_t>(f.viseme.select2, kNumVisemes - 1)] += 1 - b;
    }
    return w;
}

// FAP 2: the intensity of each expression (intensity / 63).
std::array<double, kNumExpressions> expression_weights(const FapFrame& f) {
    std::array<double, kNumExpressions> w{};
    if (f.has(2)) {
        const auto& e = f.expression;
        w[std::min<std::size_t>(e.select1, kNumExpressions - 1)] += e.intensity1 / 63.0;
        w[std::min<std::size_t>(e.select2, kNumExpressions - 1)] += e.intensity2 / 63.0;
    }
    return w;
}

// MPEG-4 codes (mpeg4-fba.md §4).
constexpr int kVisAa = 10, kVisE = 11, kVisIh = 12, kVisOh = 13, kVisOu = 14;
constexpr int kExJoy = 1, kExSadness = 2, kExAnger = 3, kExSurprise = 6;

// The VRM presets in kVrm0 order, plus surprised (VRM 1 only) last.
std::array<double, 17> vrm_values(const FapFrame& f) {
    const Arkit a = arkit_values(f);
    const auto vis = viseme_weights(f);
    const auto ex = expression_weights(f);
    const double blink_l = a[ix("EyeBlinkLeft")], blink_r = a[ix("EyeBlinkRight")];
    const double both = std::min(blink_l, blink_r);
    std::array<double, 17> r{
            std::max(vis[kVisAa], a[ix("JawOpen")]),
            std::max(vis[kVisIh], (a[ix("MouthStretchLeft")] + a[ix("MouthStretchRight")]) / 2),
            std::max(vis[kVisOu], a[ix("MouthPucker")]), vis[kVisE],
            std::max(vis[kVisOh], a[ix("MouthFunnel")]), both, blink_l - both, blink_r - both,
            ex[kExJoy], ex[kExAnger], ex[kExSadness],
            (a[ix("MouthSmileLeft")] + a[ix("MouthSmileRight")]) / 2,
            (a[ix("EyeLookUpLeft")] + a[ix("EyeLookUpRight")]) / 2,
            (a[ix("EyeLookDownLeft")] + a[ix("EyeLookDownRight")]) / 2,
            // the face's own left: out for the left eye, in for the right
            (a[ix("EyeLookOutLeft")] + a[ix("EyeLookInRight")]) / 2,
            (a[ix("EyeLookInLeft")] + a[ix("EyeLookOutRight")]) / 2, ex[kExSurprise]};
    for (double& x : r) {
        x = unit(x);
    }
    return r;
}

}  // namespace

std::optional<NameSet> parse_name_set(std::string_view name) {
    if (name == "vrm0") {
        return NameSet::Vrm0;
    }
    if (name == "vrm1") {
        return NameSet::Vrm1;
    }
    if (name == "arkit") {
        return NameSet::Arkit;
    }
    return std::nullopt;
}

std::string_view to_string(NameSet set) {
    switch (set) {
        case NameSet::Vrm0:
            return "vrm0";
        case NameSet::Vrm1:
            return "vrm1";
        case NameSet::Arkit:
            return "arkit";
    }
    return "?";
}

std::span<const std::string_view> names(NameSet set) {
    switch (set) {
        case NameSet::Vrm0:
            return kVrm0;
        case NameSet::Vrm1:
            return kVrm1;
        case NameSet::Arkit:
            return kArkit;
    }
    return {};
}

std::vector<BlendValue> to_blend(const FapFrame& frame, NameSet set) {
    std::vector<BlendValue> out;
    if (set == NameSet::Arkit) {
        const Arkit a = arkit_values(frame);
        for (std::size_t i = 0; i < kArkit.size(); ++i) {
            out.push_back({kArkit[i], static_cast<float>(a[i])});
        }
        return out;
    }
    const auto r = vrm_values(frame);
    const auto n = names(set);
    // VRM 1 has surprised after relaxed (index 12); the other rows are in the same order.
    for (std::size_t i = 0; i < n.size(); ++i) {
        const std::size_t row = set == NameSet::Vrm1 && i >= 12 ? (i == 12 ? 16 : i - 1) : i;
        out.push_back({n[i], static_cast<float>(r[row])});
    }
    return out;
}

std::string normalise_name(std::string_view name) {
    std::string s(name);
    const auto lower = [](std::string t) {
        for (char& c : t) {
            c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        }
        return t;
    };
    s = lower(s);
    if (s.size() > 2 && s[s.size() - 2] == '_' && (s.back() == 'l' || s.back() == 'r')) {
        s = s.substr(0, s.size() - 2) + (s.back() == 'l' ? "left" : "right");
    }
    std::erase(s, '_');
    return s;
}

namespace {

// Normalised name -> the canonical key from_blend reads: ARKit names as themselves, the VRM 1
// presets as their VRM 0 twins.
std::string canonical(std::string_view received) {
    std::string n = normalise_name(received);
    static const std::map<std::string, std::string, std::less<>> vrm1{
            {"aa", "a"}, {"ih", "i"},      {"ou", "u"},       {"ee", "e"},
            {"oh", "o"}, {"happy", "joy"}, {"sad", "sorrow"}, {"relaxed", "fun"}};
    if (const auto it = vrm1.find(n); it != vrm1.end()) {
        return it->second;
    }
    return n;
}

}  // namespace

FapFrame from_blend(const std::map<std::string, float, std::less<>>& values) {
    std::map<std::string, double, std::less<>> c;
    for (const auto& [name, value] : values) {
        c[canonical(name)] = unit(std::isfinite(value) ? value : 0.0);
    }
    const auto has = [&](std::string_view k) { return c.contains(k); };
    const auto get = [&](std::string_view arkit) {
        const auto it = c.find(normalise_name(arkit));
        return it == c.end() ? 0.0 : it->second;
    };
    const auto vrm = [&](std::string_view k) {
        const auto it = c.find(k);
        return it == c.end() ? 0.0 : it->second;
    };
    bool arkit = false;
    for (const auto n : kArkit) {
        arkit = arkit || has(normalise_name(n));
    }
    bool any_vrm = false;
    for (const auto n : kVrm0) {
        any_vrm = any_vrm || has(normalise_name(n));
    }
    any_vrm = any_vrm || has("surprised");

    FapFrame f;
    const auto put = [&](int fap, double v) {
        f.set(fap, static_cast<std::int32_t>(std::lround(v)));
    };
    if (arkit) {
        put(3, get("JawOpen") * full(3));
        put(14, get("JawForward") * full(14));
        put(15, (get("JawRight") - get("JawLeft")) * full(15));
        for (int side = 0; side < 2; ++side) {
            const bool left = side == 0;
            const std::string s = left ? "Left" : "Right";
            const double squint = get("EyeSquint" + s) * full(left ? 21 : 22);
            const double wide = get("EyeWide" + s);
            put(left ? 21 : 22, squint);
            put(left ? 19 : 20,
                wide > 0 ? -wide * kEyelidWide : get("EyeBlink" + s) * kEyelidClosed - squint);
            const double toward_left = left ? get("EyeLookOutLeft") - get("EyeLookInLeft")
                                            : get("EyeLookInRight") - get("EyeLookOutRight");
            put(left ? 23 : 24, toward_left * kEyeLookFull);
            put(left ? 25 : 26, (get("EyeLookDown" + s) - get("EyeLookUp" + s)) * kEyeLookFull);
            const double stretch = get("MouthStretch" + s);
            const double narrow = get("MouthFunnel") + get("MouthPucker");
            const double shift = get("MouthLeft") - get("MouthRight");
            put(left ? 6 : 7, stretch > 0
                                      ? stretch * full(6)
                                      : -narrow * kCornersIn + (left ? shift : -shift) * full(6));
            const double corner = (get("MouthSmile" + s) - get("MouthFrown" + s)) * full(12);
            put(left ? 12 : 13, corner);
            put(left ? 59 : 60, corner);
            const double press = get("MouthPress" + s) * full(8);
            put(left ? 8 : 9, press - get("MouthUpperUp" + s) * full(8));
            put(left ? 10 : 11, press - get("MouthLowerDown" + s) * full(10));
            put(left ? 41 : 42, get("CheekSquint" + s) * full(41));
            // BrowDown lowers the brow's inner two thirds (ARKit's corrugator): the outer end
            // comes back from BrowOuterUp alone, as carried_part says it travels.
            const double down = get("BrowDown" + s) * full(33);
            put(left ? 35 : 36, get("BrowOuterUp" + s) * full(35));
            put(left ? 33 : 34, -down);
            put(left ? 31 : 32, get("BrowInnerUp") * full(31) - down);
            put(left ? 39 : 40, get("CheekPuff") * full(39));
        }
        put(4, (f.value(8) + f.value(9)) / 2.0);
        put(5, (f.value(10) + f.value(11)) / 2.0);
        put(16, (get("MouthShrugLower") - get("MouthRollLower")) * full(16));
        put(17, (get("MouthShrugUpper") - get("MouthRollUpper")) * full(17));
        put(63, (get("NoseSneerLeft") + get("NoseSneerRight")) / 2 * full(63));
        put(45, get("TongueOut") * full(45));
    } else if (any_vrm) {
        put(3, vrm("a") * full(3));
        const double both = vrm("blink");
        put(19, (both + vrm("blinkleft")) * kEyelidClosed);
        put(20, (both + vrm("blinkright")) * kEyelidClosed);
        const double yaw = (vrm("lookleft") - vrm("lookright")) * kEyeLookFull;
        const double pitch = (vrm("lookdown") - vrm("lookup")) * kEyeLookFull;
        for (const int fap : {23, 24}) {
            put(fap, yaw);
        }
        for (const int fap : {25, 26}) {
            put(fap, pitch);
        }
        const double width = vrm("i") * full(6) - (vrm("u") + vrm("o")) * kCornersIn;
        put(6, width);
        put(7, width);
        for (const int fap : {12, 13, 59, 60}) {
            put(fap, vrm("fun") * full(12));
        }
    }
    if (any_vrm) {
        // E has no low-level row: it comes back as FAP 1's viseme E, weighted by the blend.
        if (vrm("e") > 0) {
            f.set_viseme({static_cast<std::uint8_t>(kVisE), 0,
                          static_cast<std::uint8_t>(std::lround(vrm("e") * 63)), false});
        }
        // The two strongest emotions as FAP 2.
        std::vector<std::pair<double, int>> ex{{vrm("joy"), kExJoy},
                                               {vrm("sorrow"), kExSadness},
                                               {vrm("angry"), kExAnger},
                                               {vrm("surprised"), kExSurprise}};
        std::sort(ex.begin(), ex.end(), [](const auto& x, const auto& y) { return x > y; });
        if (ex[0].first > 0) {
            Expression e;
            e.select1 = static_cast<std::uint8_t>(ex[0].second);
            e.intensity1 = static_cast<std::uint8_t>(std::lround(ex[0].first * 63));
            if (ex[1].first > 0) {
                e.select2 = static_cast<std::uint8_t>(ex[1].second);
                e.intensity2 = static_cast<std::uint8_t>(std::lround(ex[1].first * 63));
            }
            f.set_expression(e);
        }
    }
    return f;
}

std::vector<CarriedFap> carried_faps(NameSet set) {
    constexpr bool up = true, down = true, no = false;
    if (set == NameSet::Arkit) {
        return {{3, up, no},    {6, up, down},  {7, up, down},  {8, no, down},  {9, no, down},
                {10, no, down}, {11, no, down}, {12, up, down}, {13, up, down}, {14, up, no},
                {15, up, down}, {16, up, down}, {17, up, down}, {19, up, down}, {20, up, down},
                {21, up, no},   {22, up, no},   {23, up, down}, {24, up, down}, {25, up, down},
                {26, up, down}, {35, up, no},   {36, up, no},   {41, up, no},   {42, up, no},
                {45, up, no},   {59, up, down}, {60, up, down}, {63, up, no}};
    }
    // VRM: the mouth presets are symmetric, so a pair of corners comes back as the pair's mean;
    // Blink / Blink_L / Blink_R keep each eye's closure; the eyes come as bones, each its own.
    return {{3, up, no},      {6, up, down, 7},    {7, up, down, 6},    {12, up, no, 13},
            {13, up, no, 12}, {19, up, no, 0, 21}, {20, up, no, 0, 22}, {23, up, down},
            {24, up, down},   {25, up, down},      {26, up, down},      {59, up, no, 60},
            {60, up, no, 59}};
}

double carried_part(const CarriedFap& c, const FapFrame& frame) {
    double v = frame.value(c.fap);
    if (c.adds) {
        v += pos(frame.value(c.adds));
    }
    if (c.twin) {
        v = (v + frame.value(c.twin)) / 2;
    }
    if ((v > 0 && !c.positive) || (v < 0 && !c.negative)) {
        return 0;
    }
    return v;
}

FapFrame arkit_target(std::string_view name) {
    if (ix(name) == kArkit.size()) {
        throw std::out_of_range("not an ARKit blendshape name: '" + std::string(name) + "'");
    }
    const bool left = name.ends_with("Left");
    const bool right = name.ends_with("Right");
    const auto side = [&](int l, int r) { return left ? l : r; };
    const auto base = [&](std::string_view stem) {
        return name == std::string(stem) + (left ? "Left" : right ? "Right" : "");
    };
    FapFrame f;
    const auto put = [&](int fap, double v) {
        f.set(fap, static_cast<std::int32_t>(std::lround(v)));
    };
    if (base("EyeBlink")) {
        put(side(19, 20), kEyelidClosed);
    } else if (base("EyeSquint")) {
        put(side(21, 22), full(21));
    } else if (base("EyeWide")) {
        put(side(19, 20), -kEyelidWide);
    } else if (base("EyeLookDown") || base("EyeLookUp")) {
        put(side(25, 26), base("EyeLookDown") ? kEyeLookFull : -kEyeLookFull);
    } else if (base("EyeLookOut") || base("EyeLookIn")) {
        // +yaw is toward the face's left: out for the left eye, in for the right.
        const bool toward_left = base("EyeLookOut") == left;
        put(side(23, 24), toward_left ? kEyeLookFull : -kEyeLookFull);
    } else if (name == "JawForward") {
        put(14, full(14));
    } else if (name == "JawLeft" || name == "JawRight") {
        put(15, name == "JawRight" ? full(15) : -full(15));
    } else if (name == "JawOpen") {
        put(3, full(3));
        put(5, -full(3));  // the lower lip goes down with the jaw: MouthClose stays 0
    } else if (name == "MouthClose") {
        return mouth_close_base();  // the caller takes JawOpen's frame off
    } else if (name == "MouthFunnel" || name == "MouthPucker") {
        for (const int fap : {6, 7, 53, 54}) {
            put(fap, -kCornersIn);
        }
        if (name == "MouthFunnel") {  // apart by half a MNS0 each way: open
            put(4, -256);
            put(5, -256);
        }
    } else if (name == "MouthLeft" || name == "MouthRight") {
        const double s = name == "MouthLeft" ? full(6) : -full(6);
        put(6, s);
        put(7, -s);
        put(53, s);
        put(54, -s);
    } else if (base("MouthSmile") || base("MouthFrown")) {
        const double v = base("MouthSmile") ? full(12) : -full(12);
        put(side(12, 13), v);
        put(side(59, 60), v);
    } else if (base("MouthStretch")) {
        put(side(6, 7), full(6));
        put(side(53, 54), full(53));
    } else if (name == "MouthRollLower" || name == "MouthShrugLower") {
        put(16, name == "MouthShrugLower" ? full(16) : -full(16));
    } else if (name == "MouthRollUpper" || name == "MouthShrugUpper") {
        put(17, name == "MouthShrugUpper" ? full(17) : -full(17));
    } else if (base("MouthPress")) {
        put(side(8, 9), full(8));
        put(side(10, 11), full(8));
    } else if (base("MouthLowerDown")) {
        put(side(10, 11), -full(10));
        put(side(57, 58), -full(57));
    } else if (base("MouthUpperUp")) {
        put(side(8, 9), -full(8));
        put(side(55, 56), -full(55));
    } else if (base("BrowDown")) {
        for (const int fap : {side(31, 32), side(33, 34), side(35, 36)}) {
            put(fap, -full(fap));
        }
    } else if (name == "BrowInnerUp") {
        put(31, full(31));
        put(32, full(32));
    } else if (base("BrowOuterUp")) {
        put(side(35, 36), full(35));
    } else if (name == "CheekPuff") {
        put(39, full(39));
        put(40, full(40));
    } else if (base("CheekSquint")) {
        put(side(41, 42), full(41));
    } else if (base("NoseSneer")) {
        put(side(61, 62), full(61));
    } else if (name == "TongueOut") {
        put(45, full(45));
    }
    // MouthDimple*: no FAP moves a corner back.
    return f;
}

FapFrame mouth_close_base() {
    // The jaw open and the lower lip raised back toward the upper one. A deformer that carries
    // the lower lip with the jaw (fapcast's player does, unless a negative FAP 5 says where the
    // lip is) needs the raise; two thirds of the chin's drop, the lip being nearer the hinge.
    FapFrame f;
    f.set(3, static_cast<std::int32_t>(full(3)));
    f.set(5, static_cast<std::int32_t>(std::lround(full(3) * 2 / 3)));
    return f;
}

}  // namespace fap::avatar
