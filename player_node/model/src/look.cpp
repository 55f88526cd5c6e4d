// SPDX-License-Identifier: MIT
// The default look: the colours every renderer starts from.
#include "player/look.hpp"

namespace player {

Look default_look() {
    Look l;
    auto set = [&l](Part p, std::array<float, 3> c, float spec, float shin) {
        l.parts[static_cast<std::size_t>(p)] = Material{c, spec, shin};
    };
    const std::array<float, 3> skin{0.87f, 0.67f, 0.55f};
    for (int i = 0; i < kNumParts; ++i) {
        set(static_cast<Part>(i), skin, 0.06f, 12.f);
    }
    set(Part::Lips, {0.72f, 0.36f, 0.36f}, 0.18f, 30.f);
    set(Part::MouthInside, {0.20f, 0.06f, 0.07f}, 0.0f, 8.f);
    set(Part::UpperTeeth, {0.84f, 0.81f, 0.73f}, 0.18f, 40.f);  // lit, short of white
    set(Part::LowerTeeth, {0.80f, 0.77f, 0.69f}, 0.18f, 40.f);
    set(Part::Tongue, {0.60f, 0.26f, 0.28f}, 0.20f, 30.f);
    for (Part p : {Part::LeftEyeWhite, Part::RightEyeWhite}) {
        set(p, {0.95f, 0.94f, 0.92f}, 0.45f, 60.f);
    }
    for (Part p : {Part::LeftIris, Part::RightIris}) {
        set(p, {0.33f, 0.22f, 0.13f}, 0.5f, 60.f);
    }
    for (Part p : {Part::LeftPupil, Part::RightPupil}) {
        set(p, {0.03f, 0.03f, 0.03f}, 0.6f, 60.f);
    }
    set(Part::Brow, {0.30f, 0.21f, 0.15f}, 0.02f, 8.f);
    set(Part::Hair, {0.24f, 0.16f, 0.10f}, 0.12f, 20.f);
    set(Part::Clothes, {0.22f, 0.26f, 0.33f}, 0.03f, 8.f);
    set(Part::EyeSockets, {0.45f, 0.26f, 0.25f}, 0.0f, 8.f);  // skin in shadow
    return l;
}

}  // namespace player
