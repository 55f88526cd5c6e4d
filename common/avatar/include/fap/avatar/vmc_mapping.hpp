// SPDX-License-Identifier: MIT
// FAPs -> ARKit / VRM 0.x / VRM 1.0 blendshape values in [0, 1], and back. The face's own
// left/right throughout (MPEG-4's l/r and ARKit's Left/Right agree: no mirroring). How each row
// was derived: docs/avatar-interop.md.
#pragma once

#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fap/fap_frame.hpp"

namespace fap::avatar {

/// The name sets a VMC receiver understands.
enum class NameSet {
    Vrm0,   ///< VRM 0.x presets as UniVRM spells them on the VMC wire (A, Blink_L, Joy, ...)
    Vrm1,   ///< VRM 1.0 presets (aa, blinkLeft, happy, surprised, ...)
    Arkit,  ///< ARKit's 52 in UpperCamelCase ("perfect sync": EyeBlinkLeft ... TongueOut)
};
/// "vrm0", "vrm1", "arkit" -> the set; nullopt for anything else.
[[nodiscard]] std::optional<NameSet> parse_name_set(std::string_view name);
[[nodiscard]] std::string_view to_string(NameSet set);

/// The names of a set, in the order to_blend emits them (ARKit: Apple's group order).
[[nodiscard]] std::span<const std::string_view> names(NameSet set);

/// One /VMC/Ext/Blend/Val.
struct BlendValue {
    std::string_view name;
    float value = 0;  ///< in [0, 1]
    friend bool operator==(const BlendValue&, const BlendValue&) = default;
};

/// Every name of `set` with its value for `frame` (unmasked FAPs count as 0, the neutral face),
/// clamped to [0, 1].
[[nodiscard]] std::vector<BlendValue> to_blend(const FapFrame& frame, NameSet set);

/// A name as a receiver compares it: case folded, '_' dropped, a trailing "_L" / "_R" (or "L" /
/// "R" after '_') spelled Left / Right, so "eyeBlink_L", "EyeBlinkLeft" and "eyeblinkleft" are
/// one name, and VRM 0's "Blink_L" meets VRM 1's "blinkLeft".
[[nodiscard]] std::string normalise_name(std::string_view name);

/// The values a VMC sender set (any of the three sets, any common spelling; keys as received).
/// Returns the FAPs those names carry (see carried_faps), masked; FAP 1 / FAP 2 from the VRM
/// vowels and emotions. Unknown names are ignored, values are clamped to [0, 1] first.
[[nodiscard]] FapFrame from_blend(const std::map<std::string, float, std::less<>>& values);

/// A low-level FAP that a VMC frame of `set` brings back (the names through
/// from_blend(to_blend(f, set)), the eyes 23-26 through the eye bones, unity_pose.hpp; the head
/// 48-50 always comes as the Head bone), and on which side: a name is
/// never negative, so a FAP whose other side no name takes comes back 0 there. `twin`: the VRM
/// presets move a pair as one, so the pair's mean comes back (0: the FAP alone). `adds`: a FAP
/// whose positive part comes back inside this one (VRM's blinks carry the lids' closure, upper
/// plus lower lid, as the upper lid's FAP).
struct CarriedFap {
    int fap;
    bool positive;
    bool negative;
    int twin = 0;
    int adds = 0;
};
[[nodiscard]] std::vector<CarriedFap> carried_faps(NameSet set);
/// What the names carry of `c` in `frame`: the FAP's value (or its pair's mean), 0 on a side no
/// name takes. from_blend(to_blend(frame)) gives it back to rounding when the frame moves no
/// other FAP that shares its names.
[[nodiscard]] double carried_part(const CarriedFap& c, const FapFrame& frame);

/// The FAPs that make ARKit shape `name` (exact Apple spelling, UpperCamelCase) full: its row of
/// the table taken to 1 on its own side (the lip corners inner and outer together). A morph
/// target of that name is the face deformed by them. MouthDimple* move no FAP (an empty frame);
/// MouthClose is the difference between `mouth_close_base()` and the JawOpen frame (ARKit's
/// MouthClose is a corrective on JawOpen: the jaw open, the lips kept shut). Throws
/// std::out_of_range for a name not among the 52.
[[nodiscard]] FapFrame arkit_target(std::string_view name);
/// The jaw open with the lips kept together (FAP 5 raising the lower lip back): MouthClose's
/// target is this minus JawOpen's.
[[nodiscard]] FapFrame mouth_close_base();

/// The values at which a name reaches 1 (docs/avatar-interop.md says why each).
inline constexpr double kEyelidClosed = 1024;   ///< IRISD: close_t + close_b meet
inline constexpr double kEyelidWide = 256;      ///< IRISD: upper lid a quarter iris above neutral
inline constexpr double kEyeLookFull = 52'360;  ///< AU: 30 degrees of eyeball rotation

}  // namespace fap::avatar
