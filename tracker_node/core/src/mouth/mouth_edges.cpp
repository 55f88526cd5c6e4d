// SPDX-License-Identifier: MIT
// Mouth stage (4.2): edges along the nose-to-jaw line, energy of edge combinations per mouth shape.
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "pixel_probes.hpp"
#include "tracker/stages.hpp"

namespace tracker {
namespace {

float at(const std::vector<float>& p, int i) {
    return p[static_cast<std::size_t>(std::clamp(i, 0, static_cast<int>(p.size()) - 1))];
}

// Valley depth at i: how much darker row i is than BOTH rows 3 above and below (the lip line);
// an open cavity is dark on one side too, so it does not count as a valley.
float valley(const std::vector<float>& p, int i) {
    return std::min(at(p, i - 3), at(p, i + 3)) - at(p, i);
}

float mean_range(const std::vector<float>& p, float a, float b) {
    const int ia = static_cast<int>(std::lround(std::min(a, b)));
    const int ib = static_cast<int>(std::lround(std::max(a, b)));
    float s = 0;
    for (int i = ia; i <= ib; ++i) {
        s += at(p, i);
    }
    return s / static_cast<float>(ib - ia + 1);
}

float sq(float v) { return v * v; }

// A lip-line column beyond the sharpest depth drop still belongs to the line while its depth is
// above this fraction of the line's depth (tuned on franck 0-2499).
constexpr float kCornerEndFraction = 0.7f;
// A parted mouth widens the lip-line valley: its extent is measured where the profile climbs back
// over this fraction of the valley depth (tuned on franck 0-2499 against the GT inner-lip gap).
constexpr float kGapLevel = 0.4f;
constexpr float kGapGain = 1.0f;  // share of the extra extent given to the inner lips
// Energy cost of an opening as wide as max_open (tuned on franck 0-2499 and the closed loop).
constexpr float kWideGap = 3.0f;

// Distance from the valley bottom at `c` to where the profile climbs back over `level`, in
// direction `dir`, sub-pixel; at most `limit`.
float valley_extent(const std::vector<float>& p, float c, float level, int dir, int limit) {
    const int ic = static_cast<int>(std::lround(c));
    for (int k = 1; k <= limit; ++k) {
        const float a = at(p, ic + dir * (k - 1));
        const float b = at(p, ic + dir * k);
        if (b >= level) {
            const float t = b > a ? (level - a) / (b - a) : 1.0f;
            return std::abs(static_cast<float>(ic) +
                            static_cast<float>(dir) * (static_cast<float>(k - 1) + t) - c);
        }
    }
    return static_cast<float>(limit);
}

// The profile at a fractional index, linearly interpolated (clamped to its ends).
float sample(const std::vector<float>& p, float x) {
    const int n = static_cast<int>(p.size());
    const float xc = std::clamp(x, 0.0f, static_cast<float>(n - 1));
    const int i = std::min(static_cast<int>(xc), n - 2);
    const float t = xc - static_cast<float>(i);
    return at(p, i) * (1 - t) + at(p, i + 1) * t;
}

// How well `t` matches the profile sampled from `start` every `step`: minus the variance of the
// difference, so a uniform gray offset (lighting, a darker frame) costs nothing.
float profile_match(const std::vector<float>& p, const std::vector<float>& t, float start,
                    float step) {
    float sd = 0;
    float sdd = 0;
    for (std::size_t j = 0; j < t.size(); ++j) {
        const float d = sample(p, start + static_cast<float>(j) * step) - t[j];
        sd += d;
        sdd += d * d;
    }
    const float n = static_cast<float>(t.size());
    return -(sdd / n - sq(sd / n));
}

// Index of the best of `scores[0..n)` and its sub-pixel offset.
float best_offset(const float* scores, int n, int& best) {
    best = 0;
    for (int i = 1; i < n; ++i) {
        if (scores[i] > scores[best]) {
            best = i;
        }
    }
    if (best == 0 || best == n - 1) {
        return 0.0f;
    }
    return detail::parabola_peak(scores[best - 1], scores[best], scores[best + 1]);
}

// The lip line's end at a scale blur cannot erase: where the deep line's depth falls to
// kCornerHalfDepth of its deepest (3-column mean) within the 2 windows inside the end found. A
// symmetric blur spreads the end into a ramp but keeps that crossing in place, while the sharpest
// drop, its inside capped at the line's mean depth, moved out along the ramp into the crease
// beyond the corner (a 2.5 px defocus: 6-9 px out, and the corner's learned line depth was then
// the crease's).
constexpr float kCornerHalfDepth = 0.5f;
// An end whose inside window is shallower than that level lies in the crease: it is moved back to
// this many columns (px of the work image, IOD about 55) past the crossing, as a sharp line thins
// out past it before it ends (tuned on franck 0-599, seeds 3 and 11: 0 put the compressed clip's
// gap from 0.016 to 0.027 IOD, 2-2.5 the GT-boxes corners of the clean clip out by 0.006, 3.5
// let defocus run on again).
constexpr float kCornerPastHalf = 3.0f;

// The end `e` moved back to kCornerPastHalf columns past the half-depth crossing when its inside
// is shallower than the crossing's level and it lies further out; the row and the inside depth
// are then the crossing's.
struct HalfDepthEnd {
    float k = 0;
    int last = 0;
    float in_depth = 0;
};

HalfDepthEnd half_depth_end(const detail::DarkPath& p, const detail::LineEnd& e, int window) {
    HalfDepthEnd h{e.k, e.last, e.in_depth};
    const auto d3 = [&](int k) {
        const auto at_k = [&](int j) {
            return p.depth[static_cast<std::size_t>(std::clamp(j, 0, p.cols - 1))];
        };
        return (at_k(k - 1) + at_k(k) + at_k(k + 1)) / 3.0f;
    };
    int kd = e.last;
    float deepest = d3(kd);
    for (int k = std::max(1, e.last - 2 * window); k < e.last; ++k) {
        if (d3(k) > deepest) {
            deepest = d3(k);
            kd = k;
        }
    }
    const float level = kCornerHalfDepth * deepest;
    // An end whose inside still holds half the line's depth is on the line (a sharp line that
    // thins out): kept.
    if (deepest <= 0 || e.in_depth >= level) {
        return h;
    }
    for (int k = kd; k < e.last; ++k) {
        const float a = d3(k);
        const float b = d3(k + 1);
        if (b < level) {
            const float t = a > b ? (a - level) / (a - b) : 0.5f;
            h.k = static_cast<float>(k) + std::clamp(t, 0.0f, 1.0f) + kCornerPastHalf;
            if (h.k >= e.k) {
                return HalfDepthEnd{e.k, e.last, e.in_depth};
            }
            h.last = k;
            float in = 0;
            for (int j = 0; j < window; ++j) {
                in += p.depth[static_cast<std::size_t>(std::max(0, k - j))];
            }
            h.in_depth = in / static_cast<float>(window);
            return h;
        }
    }
    return h;
}

}  // namespace

std::string_view to_string(MouthShape s) {
    switch (s) {
        case MouthShape::Closed:
            return "closed";
        case MouthShape::Open:
            return "open";
        case MouthShape::OpenTeeth:
            return "open_teeth";
    }
    return "unknown";
}

void vertical_profile(const cv::Mat& gray, float x, int y0, int y1, int half_width,
                      std::vector<float>& profile) {
    profile.resize(static_cast<std::size_t>(std::max(0, y1 - y0 + 1)));
    for (int y = y0; y <= y1; ++y) {
        profile[static_cast<std::size_t>(y - y0)] =
                detail::column_mean(gray, x, static_cast<float>(y), half_width);
    }
}

void extract_edges(const std::vector<float>& p, float min_strength, std::vector<Edge>& edges) {
    edges.clear();
    const int n = static_cast<int>(p.size());
    if (n < 5) {
        return;
    }
    // Smoothed central difference: [1 2 1] of (p[i+1] - p[i-1]) / 2.
    const auto g = [&](int i) {
        const auto d = [&](int k) { return 0.5f * (at(p, k + 1) - at(p, k - 1)); };
        return 0.25f * d(i - 1) + 0.5f * d(i) + 0.25f * d(i + 1);
    };
    for (int i = 1; i + 1 < n; ++i) {
        const float c = g(i);
        if (std::abs(c) < min_strength) {
            continue;
        }
        const float a = g(i - 1);
        const float b = g(i + 1);
        const bool is_max = c > 0 && c >= a && c > b;
        const bool is_min = c < 0 && c <= a && c < b;
        if (is_max || is_min) {
            edges.push_back({static_cast<float>(i) + detail::parabola_peak(a, c, b), c});
        }
    }
}

MouthModel learn_mouth(const std::vector<float>& p, int line_min, int line_max, int max_lip,
                       float line_hint) {
    MouthModel m;
    // The deepest valley of rows lo..hi.
    float best = -1e9f;
    int bi = line_min;
    const auto deepest = [&](int lo, int hi) {
        best = -1e9f;
        bi = lo;
        for (int i = lo; i <= hi; ++i) {
            const float v = valley(p, i);
            if (v > best) {
                best = v;
                bi = i;
            }
        }
    };
    if (line_hint >= 0) {
        // The hint replaces the range (it may come from a wider search than the range allows).
        const int n = static_cast<int>(p.size());
        const int lo =
                std::clamp(static_cast<int>(std::floor(line_hint - 1.5f)), 1, std::max(1, n - 2));
        const int hi =
                std::clamp(static_cast<int>(std::ceil(line_hint + 1.5f)), lo, std::max(lo, n - 2));
        deepest(lo, hi);
    }
    // No valley at the hint (a smeared first frame whose long dark row is not the lip line's row
    // on this profile): the line is searched over the range instead.
    if (line_hint < 0 || best <= 0) {
        deepest(line_min, line_max);
    }
    m.lip_line = static_cast<float>(bi) +
                 detail::parabola_peak(valley(p, bi - 1), best, valley(p, bi + 1));
    m.line_depth = std::max(3.0f, best);
    std::vector<Edge> edges;
    extract_edges(p, 0.5f, edges);
    float bu = 0;
    float bl = 0;
    m.upper_outer = m.lip_line - 0.5f * static_cast<float>(max_lip);
    m.lower_outer = m.lip_line + 0.6f * static_cast<float>(max_lip);
    for (const Edge& e : edges) {
        const float d = e.pos - m.lip_line;
        if (d <= -2.5f && d >= -static_cast<float>(max_lip) && std::abs(e.strength) > bu) {
            bu = std::abs(e.strength);
            m.upper_outer = e.pos;
            m.upper_sign = e.strength > 0 ? 1.0f : -1.0f;
        }
        if (d >= 3.5f && d <= static_cast<float>(max_lip) * 1.3f && std::abs(e.strength) > bl) {
            bl = std::abs(e.strength);
            m.lower_outer = e.pos;
            m.lower_sign = e.strength > 0 ? 1.0f : -1.0f;
        }
    }
    m.upper_strength = std::max(1.0f, bu);
    m.lower_strength = std::max(1.0f, bl);
    return m;
}

MouthFit fit_mouth(const std::vector<float>& p, const MouthModel& m, float shift,
                   const MouthFit* prev, float max_open) {
    std::vector<Edge> edges;
    extract_edges(p, 0.8f, edges);
    const float line = m.lip_line + shift;
    const float tu0 = m.lip_line - m.upper_outer;  // neutral upper lip thickness
    const float tl0 = m.lower_outer - m.lip_line;  // neutral lower lip thickness
    const float lip_level = 0.5f * (mean_range(p, m.upper_outer + shift, line - 1.5f) +
                                    mean_range(p, line + 1.5f, m.lower_outer + shift));

    // Best outer contour for a given inner edge: strongest edge of the learned sign whose lip
    // thickness stays close to the neutral one (lips keep their thickness as the mouth opens).
    const auto best_outer = [&](float inner, float t0, float sign, float strength, int dir,
                                float& pos) {
        float best = -1.0f - 0.0f;
        pos = inner + static_cast<float>(dir) * t0;
        for (const Edge& e : edges) {
            if (e.strength * sign <= 0) {
                continue;
            }
            const float t = (e.pos - inner) * static_cast<float>(dir);
            if (t < 1.5f) {
                continue;
            }
            const float v = std::abs(e.strength) / strength - sq(t - t0) / (0.3f * t0 * t0 + 2);
            if (v > best) {
                best = v;
                pos = e.pos;
            }
        }
        return best;
    };
    const auto temporal = [&](float ui, float li) {
        if (prev == nullptr) {
            return 0.0f;
        }
        return 0.01f * (sq(ui - prev->upper_inner) + sq(li - prev->lower_inner));
    };

    MouthFit best;
    best.energy = -1e9f;
    const auto consider = [&](MouthShape shape, float a, float b, float inner_energy) {
        float u = 0;
        float l = 0;
        const float eu = best_outer(a, tu0, m.upper_sign, m.upper_strength, -1, u);
        const float el = best_outer(b, tl0, m.lower_sign, m.lower_strength, +1, l);
        const float e = inner_energy + 0.5f * (eu + el) - temporal(a, b);
        if (e > best.energy) {
            best = {shape, u, a, b, l, e};
        }
    };

    // Closed: one dark lip line near its predicted place.
    const int c0 = static_cast<int>(std::floor(line - 4));
    const int c1 = static_cast<int>(std::ceil(line + 5));
    for (int i = c0; i <= c1; ++i) {
        const float v = valley(p, i);
        if (v < valley(p, i - 1) || v < valley(p, i + 1) || v <= 0) {
            continue;
        }
        const float c = static_cast<float>(i) +
                        detail::parabola_peak(valley(p, i - 1), v, valley(p, i + 1));
        // The inner lip contours are the edges of the dark line between the lips: where the
        // profile climbs back out of the valley. A slightly parted mouth is still one valley,
        // only wider. (The line's own width was once taken off, which put both inner lips on the
        // valley bottom of a closed mouth, 1-2 px inside the contours the GT marks.)
        const float level = at(p, i) + kGapLevel * v;
        const float up = valley_extent(p, c, level, -1, 8);
        const float down = valley_extent(p, c, level, +1, 8);
        consider(MouthShape::Closed, c - kGapGain * up, c + kGapGain * down,
                 v / m.line_depth + 0.15f);
    }
    // Open: an upper inner edge `a` and a lower inner edge `b` enclosing a cavity that is darker
    // than the lips (Open), or brighter teeth with a dark band (OpenTeeth).
    for (const Edge& ea : edges) {
        if (ea.pos < line - 5 || ea.pos > line + 4) {
            continue;
        }
        for (const Edge& eb : edges) {
            const float gap = eb.pos - ea.pos;
            if (gap < 4 || gap > max_open || eb.strength <= 0) {
                continue;
            }
            const float cavity = mean_range(p, ea.pos + 1, eb.pos - 1);
            // Wide openings are rare in speech, and a wide "gap" is more often the lower lip's
            // own outer contour taken for the inner one (both edges get brighter downwards).
            const float edge_e = (std::abs(ea.strength) + std::abs(eb.strength)) / m.line_depth -
                                 kWideGap * sq(gap / max_open);
            if (ea.strength < 0 && cavity < lip_level) {
                consider(MouthShape::Open, ea.pos, eb.pos,
                         0.5f * edge_e + (lip_level - cavity) / m.line_depth);
            } else if (ea.strength > 0) {
                // Teeth: bright just under the upper lip; the lower inner edge still goes up.
                const float teeth = mean_range(p, ea.pos + 1, ea.pos + 2);
                if (teeth > lip_level) {
                    consider(MouthShape::OpenTeeth, ea.pos, eb.pos,
                             0.5f * edge_e + 0.5f * (teeth - lip_level) / m.line_depth);
                }
            }
        }
    }
    if (best.energy < -1e8f) {
        best = {MouthShape::Closed, m.upper_outer + shift, line, line, m.lower_outer + shift, 0};
    }
    return best;
}

LipProfiles learn_lip_profiles(const std::vector<float>& p, float line, int upper_len,
                               int lower_len) {
    LipProfiles m;
    if (p.size() < 2) {
        return m;
    }
    for (int j = 0; j < upper_len; ++j) {
        m.upper.push_back(sample(p, line - static_cast<float>(upper_len - j)));
    }
    for (int j = 0; j < lower_len; ++j) {
        m.lower.push_back(sample(p, line + static_cast<float>(1 + j)));
    }
    const int i = static_cast<int>(std::lround(line));
    m.line_depth = valley(p, i);
    const float level = at(p, i) + kGapLevel * std::max(0.0f, m.line_depth);
    m.line_above = valley_extent(p, line, level, -1, 8);
    m.line_width = m.line_above + valley_extent(p, line, level, +1, 8);
    return m;
}

LipOpening match_lip_profiles(const std::vector<float>& p, const LipProfiles& m, float line,
                              float scale, int upper_range, int lower_range) {
    LipOpening o{line, line};
    if (m.upper.empty() || m.lower.empty() || p.size() < 2) {
        return o;
    }
    constexpr int kMaxSteps = 128;
    std::array<float, kMaxSteps> scores{};
    // The upper lip first: it moves little against the face.
    upper_range = std::clamp(upper_range, 1, (kMaxSteps - 1) / 2);
    const float nu = static_cast<float>(m.upper.size()) * scale;
    const int nup = 2 * upper_range + 1;
    for (int i = 0; i < nup; ++i) {
        const float at_line = line + static_cast<float>(i - upper_range);
        scores[static_cast<std::size_t>(i)] = profile_match(p, m.upper, at_line - nu, scale);
    }
    int bu = 0;
    const float fu = best_offset(scores.data(), nup, bu);
    const float upper = line + static_cast<float>(bu - upper_range);
    o.upper_line = upper + fu;
    // The lower lip (with the chin under it) from just above the upper lip's line down: the jaw
    // carries it.
    constexpr int kAbove = 3;
    const int nlo = std::clamp(lower_range + kAbove + 1, 1, kMaxSteps);
    for (int i = 0; i < nlo; ++i) {
        const float at_line = upper + static_cast<float>(i - kAbove);
        scores[static_cast<std::size_t>(i)] = profile_match(p, m.lower, at_line + scale, scale);
    }
    int bl = 0;
    const float fl = best_offset(scores.data(), nlo, bl);
    o.lower_line = upper + static_cast<float>(bl - kAbove) + fl;
    return o;
}

cv::Point2f follow_lip_line(const cv::Mat& gray, cv::Point2f start, int dir, float max_len,
                            float end_fraction, float slope) {
    const auto depth_at = [&](float x, float y) {
        const float c = detail::column_mean(gray, x, y, 0);
        return 0.5f * (detail::column_mean(gray, x, y - 3, 0) +
                       detail::column_mean(gray, x, y + 3, 0)) -
               c;
    };
    // The deepest of the rows y-radius..y+radius in column x: {depth, row}; the first wins ties.
    auto deepest_row = [&](float x, float y, float radius) {
        float bd = -1e9f;
        float by = y;
        for (float dy = -radius; dy <= radius; dy += 1) {
            const float d = depth_at(x, y + dy);
            if (d > bd) {
                bd = d;
                by = y + dy;
            }
        }
        return std::pair{bd, by};
    };
    // Settle on the darkest row near the start and take the depth over the first few columns.
    float y = start.y;
    float d0 = 0;
    const float dy_step = static_cast<float>(dir) * slope;
    for (int k = 0; k < 4; ++k) {
        const float x = start.x + static_cast<float>(dir * k);
        y += k > 0 ? dy_step : 0.0f;
        const auto [bd, by] = deepest_row(x, y, 2);
        y = by;
        d0 += bd / 4.0f;
    }
    if (d0 <= 1.0f) {
        return {start.x + static_cast<float>(dir) * 0.5f * max_len, start.y};
    }
    float last_x = start.x;
    float last_y = y;
    float last_d = d0;
    int weak = 0;
    for (int k = 1; static_cast<float>(k) <= max_len; ++k) {
        const float x = start.x + static_cast<float>(dir * k);
        if (x < 2 || x > static_cast<float>(gray.cols - 3)) {
            break;
        }
        y += dy_step;
        const auto [bd, by] = deepest_row(x, y, 1);
        // One weak column is noise; two in a row end the line.
        if (bd < end_fraction * d0 && ++weak < 2) {
            y = by;
            continue;
        }
        if (bd < end_fraction * d0) {
            // Interpolate where the depth crosses the threshold between the last two columns.
            const float thr = end_fraction * d0;
            const float f = (last_d - bd) > 1e-3f ? (last_d - thr) / (last_d - bd) : 0.5f;
            return {last_x + static_cast<float>(dir) * std::clamp(f, 0.0f, 1.0f), last_y};
        }
        weak = 0;
        y = by;
        last_x = x;
        last_y = y;
        last_d = bd;
    }
    return {last_x, last_y};
}

LipCornerFit find_lip_corner(const cv::Mat& gray, cv::Point2f start, int dir, int max_len,
                             float slope, float predicted_x, float prior_px, float ref_depth,
                             int window, int half_gap) {
    LipCornerFit fit;
    if (gray.cols < 8 || gray.rows < 8) {
        return fit;
    }
    // Smiles lift the corners by a few pixels: a band of 9 rows either side of the straight line,
    // 1 row per column at most, keeps the path on one line.
    detail::DarkPath path;
    const float predicted_k = (predicted_x - start.x) * static_cast<float>(dir);
    float ref = std::max(1.0f, ref_depth);
    if (ref_depth <= 0) {
        // Learn the line's depth from the path itself: the inner 70 % up to the predicted corner.
        detail::trace_dark_path(gray, start, dir, max_len, slope, 9, 2, 3.0f, {half_gap, true},
                                path);
        const int m = std::clamp(static_cast<int>(0.7f * predicted_k), window, path.cols);
        float sum = 0;
        for (int k = 0; k < m; ++k) {
            sum += std::max(0.0f, path.depth[static_cast<std::size_t>(k)]);
        }
        ref = std::max(2.0f, m > 0 ? sum / static_cast<float>(m) : 0.0f);
    }
    detail::trace_dark_path(gray, start, dir, max_len, slope, 9, 2, 0.15f * ref, {half_gap, true},
                            path);
    if (path.cols < 2 * window + 2) {
        return fit;
    }
    const detail::LineEnd e =
            detail::find_line_end(path, window, ref, ref / std::max(1.0f, prior_px * prior_px),
                                  predicted_k, kCornerEndFraction, /*squared_drop=*/true);
    if (e.step == 0 && !e.valid) {
        return fit;
    }
    // Only where the line's depth is learned (init): tracking's reference is then the line's own
    // depth, not the crease's, and pulling back there too cost the clean clip's GT-boxes corners.
    const HalfDepthEnd h =
            ref_depth > 0 ? HalfDepthEnd{e.k, e.last, e.in_depth} : half_depth_end(path, e, window);
    fit.corner = {start.x + static_cast<float>(dir) * h.k,
                  path.y[static_cast<std::size_t>(h.last)]};
    fit.line_depth = h.in_depth;
    fit.step = e.step;
    fit.valid = e.valid;
    return fit;
}

std::optional<float> find_lip_line(const cv::Mat& gray, float x, float y_min, float y_max,
                                   int half_len, float slope) {
    std::optional<float> best_y;
    float best = 0;
    // A narrow gap: the dark upper lip may lie 3 px above the line.
    const detail::ValleySpec v{2, true};
    detail::DarkPath path;
    for (float y = std::floor(y_min); y <= y_max; y += 1) {
        const float d = detail::valley_depth(gray, x, y, v);
        if (d <= 0 || d < detail::valley_depth(gray, x, y - 1, v) ||
            d < detail::valley_depth(gray, x, y + 1, v)) {
            continue;
        }
        float sum = 0;
        int n = 0;
        for (const int dir : {-1, 1}) {
            detail::trace_dark_path(gray, {x, y}, dir, half_len, slope, 3, 0, 0.1f * d, v, path);
            for (int k = 0; k < path.cols; ++k) {
                sum += std::max(0.0f, path.depth[static_cast<std::size_t>(k)]);
            }
            n += path.cols;
        }
        const float mean = n > 0 ? sum / static_cast<float>(n) : 0.0f;
        if (mean > best) {
            best = mean;
            best_y = y + detail::parabola_peak(detail::valley_depth(gray, x, y - 1, v), d,
                                               detail::valley_depth(gray, x, y + 1, v));
        }
    }
    return best_y;
}

}  // namespace tracker
