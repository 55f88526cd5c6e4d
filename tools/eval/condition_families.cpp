// SPDX-License-Identifier: MIT
#include "condition_families.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

namespace tracker::test {

namespace {

/// std::mt19937_64's output is the same on every standard library; the uniform draws are made
/// from it here (the distributions of <random> are not), so a seed gives the same settings on
/// every machine.
class Rng {
public:
    explicit Rng(std::uint64_t seed) : engine_(seed) {}
    /// lo <= x < hi.
    double uniform(double lo, double hi) {
        const double u = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
        return lo + u * (hi - lo);
    }
    /// lo <= n < hi.
    int uniform(int lo, int hi) {
        return std::min(hi - 1, lo + static_cast<int>(uniform(0.0, 1.0) * (hi - lo)));
    }

private:
    std::mt19937_64 engine_;
};

// What each family changes; "pair" combines two families of different groups.
enum class Group { Tone, Colour, Optics, Sensor, Coding, Rate };

struct FamilySpec {
    ConditionFamily family;
    Group group;
    void (*draw)(Rng&, DrawnSettings&);
};

double uniform(Rng& rng, double lo, double hi) { return rng.uniform(lo, hi); }
/// Log-uniform between lo and hi (both > 0): as many draws under the geometric middle as above.
double log_uniform(Rng& rng, double lo, double hi) {
    return std::exp(rng.uniform(std::log(lo), std::log(hi)));
}

void draw_exposure(Rng& rng, DrawnSettings& s) {
    // A third crushed shadows (a negative offset), a third blown highlights (gain > 1.4), a third
    // anywhere in the range; the face's middle gray (about 140) stays between 30 and 225.
    for (;;) {
        const int kind = rng.uniform(0, 3);
        if (kind == 0) {
            s.exposure_gain = uniform(rng, 0.8, 1.3);
            s.exposure_offset = uniform(rng, -75, -30);
        } else if (kind == 1) {
            s.exposure_gain = uniform(rng, 1.4, 2.0);
            s.exposure_offset = uniform(rng, -20, 30);
        } else {
            s.exposure_gain = log_uniform(rng, 0.45, 2.0);
            s.exposure_offset = uniform(rng, -60, 40);
        }
        const double mid = s.exposure_gain * 140 + s.exposure_offset;
        if (mid >= 30 && mid <= 225) {
            return;
        }
    }
}
void draw_gamma(Rng& rng, DrawnSettings& s) { s.gamma = log_uniform(rng, 0.5, 2.2); }
void draw_contrast(Rng& rng, DrawnSettings& s) {
    s.contrast = log_uniform(rng, 0.35, 1.8);
    s.exposure_offset = uniform(rng, -15, 15);
}
void draw_white_balance(Rng& rng, DrawnSettings& s) {
    s.gain_r = log_uniform(rng, 0.55, 1.6);
    s.gain_b = log_uniform(rng, 0.55, 1.6);
    s.gain_g = log_uniform(rng, 0.85, 1.15);
}
void draw_defocus(Rng& rng, DrawnSettings& s) { s.defocus_px = uniform(rng, 1.0, 3.5); }
void draw_noise(Rng& rng, DrawnSettings& s) { s.noise_sigma = uniform(rng, 3, 16); }
// A video codec at a bit rate (log-uniform in [rate_lo, rate_hi], whole kbit/s) or, as often, at
// a constant quantiser in [q_lo, q_end).
void draw_codec(Rng& rng, DrawnSettings& s, const char* codec, double rate_lo, double rate_hi,
                int q_lo, int q_end) {
    s.codec = codec;
    if (rng.uniform(0, 2) == 0) {
        s.bit_rate =
                static_cast<int>(std::lround(log_uniform(rng, rate_lo, rate_hi) / 1000)) * 1000;
    } else {
        s.quantiser = rng.uniform(q_lo, q_end);
    }
}
void draw_h264(Rng& rng, DrawnSettings& s) {
    draw_codec(rng, s, "h264", 32'000, 200'000, 30, 47);  // qp 30..46
}
void draw_vp8(Rng& rng, DrawnSettings& s) {
    draw_codec(rng, s, "vp8", 48'000, 300'000, 40, 64);  // q 40..63
}
void draw_jpeg(Rng& rng, DrawnSettings& s) {
    s.codec = "jpeg";
    s.quantiser = rng.uniform(5, 36);  // quality 5..35
}
void draw_half_rate(Rng& rng, DrawnSettings& s) {
    s.frame_step = 2;
    s.frame_phase = rng.uniform(0, 2);  // in a pair; alone, each draw takes its own phase
}
void draw_dark(Rng& rng, DrawnSettings& s) {
    // A darker room of another kind than a gain: an offset pushes the shadows to black, then a
    // camera gamma darkens the rest; the face stays plainly visible (middle gray >= 30).
    for (;;) {
        s.exposure_offset = uniform(rng, -75, -20);
        s.exposure_gain = uniform(rng, 0.85, 1.15);
        s.gamma = uniform(rng, 1.2, 2.2);
        const double mid =
                255 *
                std::pow(std::clamp(140 * s.exposure_gain + s.exposure_offset, 0.0, 255.0) / 255,
                         s.gamma);
        if (mid >= 30) {
            return;
        }
    }
}

const std::vector<FamilySpec>& specs() {
    static const std::vector<FamilySpec> kSpecs{
            {{"exposure",
              "v' = gain v + offset: shadows crushed (gain 0.8-1.3, offset -75..-30), highlights "
              "blown (gain 1.4-2.0, offset -20..30) or gain 0.45-2.0 and offset -60..40; middle "
              "gray 30-225"},
             Group::Tone,
             draw_exposure},
            {{"gamma", "v' = 255 (v / 255)^g, g 0.5-2.2 (log-uniform)"}, Group::Tone, draw_gamma},
            {{"contrast", "v' = 128 + c (v - 128) + offset, c 0.35-1.8, offset -15..15"},
             Group::Tone,
             draw_contrast},
            {{"white_balance",
              "colour cast before the frame turns gray: red and blue gains 0.55-1.6, green "
              "0.85-1.15"},
             Group::Colour,
             draw_white_balance},
            {{"defocus", "a defocused lens: disc blur of radius 1-3.5 px"},
             Group::Optics,
             draw_defocus},
            {{"noise", "Gaussian sensor noise, sigma 3-16 gray levels"}, Group::Sensor, draw_noise},
            {{"h264",
              "libx264 round trip: constant rate 32-200 kbit/s or constant qp 30-46 (GOP 250, no "
              "B frames, zerolatency)"},
             Group::Coding,
             draw_h264},
            {{"vp8",
              "libvpx VP8 round trip (no lag, one thread): constant rate 48-300 kbit/s or constant "
              "q 40-63"},
             Group::Coding,
             draw_vp8},
            {{"jpeg", "every frame a JPEG of quality 5-35"}, Group::Coding, draw_jpeg},
            {{"half_rate", "every second frame only (12.5 fps), either phase", 2},
             Group::Rate,
             draw_half_rate},
            {{"dark",
              "a darker room of another kind: offset -75..-20 (shadows to black), gain 0.85-1.15, "
              "then gamma 1.2-2.2; middle gray >= 30"},
             Group::Tone,
             draw_dark},
    };
    return kSpecs;
}

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
    // splitmix64 of the combination: unrelated streams for neighbouring seeds and draws.
    std::uint64_t z = a * 0x9E3779B97F4A7C15ull + b + 0x632BE59BD9B4E019ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

}  // namespace

const std::vector<ConditionFamily>& condition_families() {
    static const std::vector<ConditionFamily> kFamilies = [] {
        std::vector<ConditionFamily> f;
        for (const FamilySpec& s : specs()) {
            f.push_back(s.family);
        }
        f.push_back({"pair",
                     "two of the families above, of different kinds (tone, colour, "
                     "optics, sensor, coding, rate), each drawn in its range"});
        return f;
    }();
    return kFamilies;
}

std::string describe(const DrawnSettings& s) {
    std::string out;
    char buf[96];
    const auto add = [&](const char* text) {
        out += (out.empty() ? "" : ", ") + std::string(text);
    };
    if (s.gain_b != 1 || s.gain_g != 1 || s.gain_r != 1) {
        std::snprintf(buf, sizeof buf, "colour gains R %.2f G %.2f B %.2f", s.gain_r, s.gain_g,
                      s.gain_b);
        add(buf);
    }
    if (s.defocus_px > 0) {
        std::snprintf(buf, sizeof buf, "defocus r %.1f px", s.defocus_px);
        add(buf);
    }
    if (s.exposure_gain != 1 || s.exposure_offset != 0) {
        std::snprintf(buf, sizeof buf, "exposure x%.2f %+.0f", s.exposure_gain, s.exposure_offset);
        add(buf);
    }
    if (s.gamma != 1) {
        std::snprintf(buf, sizeof buf, "gamma %.2f", s.gamma);
        add(buf);
    }
    if (s.contrast != 1) {
        std::snprintf(buf, sizeof buf, "contrast %.2f", s.contrast);
        add(buf);
    }
    if (s.noise_sigma > 0) {
        std::snprintf(buf, sizeof buf, "noise sigma %.1f", s.noise_sigma);
        add(buf);
    }
    if (s.codec == "jpeg") {
        std::snprintf(buf, sizeof buf, "JPEG quality %d", s.quantiser);
        add(buf);
    } else if (!s.codec.empty()) {
        const char* name = s.codec == "h264" ? "H.264" : "VP8";
        if (s.bit_rate > 0) {
            std::snprintf(buf, sizeof buf, "%s %d kbit/s", name, s.bit_rate / 1000);
        } else {
            std::snprintf(buf, sizeof buf, "%s %s %d", name, s.codec == "h264" ? "qp" : "q",
                          s.quantiser);
        }
        add(buf);
    }
    if (s.frame_step > 1) {
        std::snprintf(buf, sizeof buf, "1 frame in %d (phase %d)", s.frame_step, s.frame_phase);
        add(buf);
    }
    return out.empty() ? "nothing" : out;
}

Degradation draw_condition(const std::string& family, std::uint64_t seed, int draw) {
    const auto& all = specs();
    Degradation d;
    d.name = family + "." + std::to_string(draw);
    d.kind = DegradationKind::Drawn;
    d.family = family;
    std::uint64_t index = 0;
    for (; index < all.size() && all[index].family.name != family; ++index) {
    }
    const bool pair = family == "pair";
    if (index == all.size() && !pair) {
        throw std::invalid_argument("unknown condition family '" + family + "'");
    }
    Rng rng(mix(mix(seed, pair ? 1000 : index), static_cast<std::uint64_t>(draw)));
    if (pair) {
        const int n = static_cast<int>(all.size());
        const int a = rng.uniform(0, n);
        int b = rng.uniform(0, n - 1);
        while (b == a ||
               all[static_cast<std::size_t>(b)].group == all[static_cast<std::size_t>(a)].group) {
            b = (b + 1) % n;
        }
        all[static_cast<std::size_t>(a)].draw(rng, d.drawn);
        all[static_cast<std::size_t>(b)].draw(rng, d.drawn);
        d.what = all[static_cast<std::size_t>(a)].family.name + " + " +
                 all[static_cast<std::size_t>(b)].family.name + ": " + describe(d.drawn);
    } else {
        all[index].draw(rng, d.drawn);
        if (d.drawn.frame_step > 1) {
            d.drawn.frame_phase = draw % d.drawn.frame_step;  // its distinct draws: each phase
        }
        d.what = describe(d.drawn);
    }
    return d;
}

}  // namespace tracker::test
