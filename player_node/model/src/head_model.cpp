// SPDX-License-Identifier: MIT
// The default head: a sculpted implicit skull/jaw/neck blank, face features as height fields, a
// lip slit sewn to a mouth bag, eye openings over separate eyeballs, teeth, tongue and ears.
#include "player/head_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "fap/error.hpp"

namespace player {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr std::uint32_t kNoVertex = 0xffffffffU;  // grid node skipped on a coarse column

struct P3 {
    double x = 0, y = 0, z = 0;
};
P3 operator+(P3 a, P3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
P3 operator-(P3 a, P3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
P3 operator*(P3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot(P3 a, P3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
P3 cross(P3 a, P3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double norm(P3 a) { return std::sqrt(dot(a, a)); }
P3 normalized(P3 a) { return a * (1.0 / norm(a)); }
P3 mix(P3 a, P3 b, double t) { return a + (b - a) * t; }

double clamp01(double t) { return std::clamp(t, 0.0, 1.0); }
double smoothstep(double e0, double e1, double x) {
    const double t = clamp01((x - e0) / (e1 - e0));
    return t * t * (3 - 2 * t);
}
/// Compact C1 bump: 1 at the centre, 0 outside the ellipse (rx, ry).
double bump(double dx, double dy, double rx, double ry) {
    const double q = 1.0 - (dx / rx) * (dx / rx) - (dy / ry) * (dy / ry);
    return q > 0 ? q * q : 0.0;
}
double smin(double a, double b, double k) {
    const double h = std::max(k - std::abs(a - b), 0.0) / k;
    return std::min(a, b) - h * h * k * 0.25;
}
double smax(double a, double b, double k) { return -smin(-a, -b, k); }

// ---- Anthropometry (metres). The feature point layout follows MPEG-4's neutral face. ----
constexpr double kEyeX = 0.0315;  // pupil half-separation: ES0 = 63 mm
constexpr double kEyeY = 0.030;
constexpr double kEyeRadius = 0.0125;  // eyeball
constexpr double kLidRadius = 0.0134;  // lid margin sphere around the eyeball centre
constexpr double kEyeHalfWidth = 0.0135;
constexpr double kIrisHalf = 0.0056;  // half the lid opening = iris radius: IRISD0 ~ 11 mm
constexpr double kMouthY = -0.038;
constexpr double kMouthCorner = 0.0245;  // inner lip corner; the outer corner is one column out
constexpr double kNoseBaseY = -0.017;
constexpr P3 kRayOrigin{0.0, 0.005, -0.005};
constexpr double kNeckCut = -0.162;           // flat bottom of the neck (y)
constexpr P3 kSpineTop{0.0, -0.040, -0.028};  // 7.1, centre of head rotation

double superellipsoid(P3 p, P3 c, P3 r, double n) {
    const double s = std::pow(std::abs((p.x - c.x) / r.x), n) +
                     std::pow(std::abs((p.y - c.y) / r.y), n) +
                     std::pow(std::abs((p.z - c.z) / r.z), n);
    return (std::pow(s, 1.0 / n) - 1.0) * std::min({r.x, r.y, r.z});
}

/// Signed-distance-like field of the featureless head: cranium, jaw and neck, smoothly merged.
double blank_field(P3 p) {
    const double cranium = superellipsoid(p, {0.0, 0.044, -0.010}, {0.0745, 0.097, 0.099}, 2.6);
    const double face = superellipsoid(p, {0.0, -0.010, 0.022}, {0.064, 0.066, 0.070}, 2.4);
    const double taper = 1.0 - 0.42 * smoothstep(-0.01, 0.09, p.z);
    const double jaw = superellipsoid(p, {0.0, -0.055, 0.028}, {0.051 * taper, 0.031, 0.060}, 2.5);
    const double neck_r = 0.053 - 0.004 * smoothstep(-0.06, -0.16, p.y);
    const double neck = std::max(std::hypot(p.x, (p.z + 0.020) * 1.08) - neck_r,
                                 std::max(p.y - 0.0, -0.165 - p.y));
    double f = smin(cranium, face, 0.02);
    f = smin(f, jaw, 0.018);
    f = smin(f, neck, 0.03);
    return std::max(f, kNeckCut - p.y);
}

P3 direction(double phi, double theta) {
    return {std::sin(phi) * std::cos(theta), std::sin(theta), std::cos(phi) * std::cos(theta)};
}

/// Outermost crossing of the blank along a ray from kRayOrigin.
P3 blank_point(P3 dir) {
    double t_out = 0.40, t_in = 0.40;
    for (double t = 0.40; t > 0.0; t -= 0.003) {
        if (blank_field(kRayOrigin + dir * t) < 0) {
            t_in = t;
            break;
        }
        t_out = t;
    }
    for (int i = 0; i < 30; ++i) {
        const double tm = 0.5 * (t_in + t_out);
        (blank_field(kRayOrigin + dir * tm) < 0 ? t_in : t_out) = tm;
    }
    return kRayOrigin + dir * (0.5 * (t_in + t_out));
}

double upper_border_height(double x) {  // vermilion border above the mouth line, with Cupid's bow
    const double u = std::min(std::abs(x) / (kMouthCorner + 0.0015), 1.0);
    return 0.0082 * std::pow(1.0 - std::pow(u, 2.2), 0.7) - 0.0008 * std::exp(-x * x / 9e-6) +
           0.0004 * std::exp(-std::pow((std::abs(x) - 0.0055) / 0.003, 2));
}
double lower_border_depth(double x) {
    const double u = std::min(std::abs(x) / (kMouthCorner + 0.0015), 1.0);
    return 0.0100 * std::pow(1.0 - u * u, 0.6);
}

/// Forward (z) relief of the face over the blank, at face-plane point (x, y).
double face_relief(double x, double y) {
    const double ax = std::abs(x);
    double d = 0.0;
    // Nose: bridge from the nasion to the tip, rounded tip, alar wings.
    constexpr double kNasion = 0.034, kTip = -0.002;
    const double t = clamp01((kNasion - y) / (kNasion - kTip));
    const double env = smoothstep(kNoseBaseY + 0.001, kTip - 0.001, y) *
                       (1.0 - smoothstep(kNasion, kNasion + 0.012, y));
    const double wb = 0.0068 + 0.0048 * t;
    const double bridge =
            (0.003 + 0.0165 * std::pow(t, 1.2)) * std::exp(-1.7 * x * x / (wb * wb)) * env;
    const double tip = 0.0055 * bump(x, y - kTip, 0.0105, 0.0105);
    const double alae = 0.0085 * bump(ax - 0.0128, y + 0.0105, 0.0078, 0.0068);
    d += smax(bridge + tip, alae, 0.004);
    // Eye sockets, the hollow under the inner brow, the brow ridge and glabella.
    d -= 0.0105 * bump(ax - kEyeX, y - kEyeY - 0.001, 0.024, 0.019);
    d -= 0.003 * bump(ax - kEyeX + 0.009, y - kEyeY - 0.011, 0.011, 0.008);
    d += 0.0045 *
         std::exp(-std::pow((y - 0.049 + 0.05 * (ax - 0.03) * (ax - 0.03) * 10) / 0.008, 2)) *
         (1.0 - smoothstep(0.05, 0.068, ax));
    d += 0.002 * bump(x, y - 0.045, 0.014, 0.012);
    // Cheekbones, cheek hollows, temples.
    d += 0.0065 * bump(ax - 0.047, y - 0.001, 0.028, 0.020);
    d -= 0.003 * bump(ax - 0.050, y + 0.036, 0.020, 0.020);
    d -= 0.003 * bump(ax - 0.066, y - 0.045, 0.014, 0.020);
    // Muzzle (upper lip skin), philtrum, lips, mentolabial sulcus, chin.
    d += 0.0052 * bump(x, y - kMouthY - 0.004, 0.034, 0.026);
    const double phil_env = smoothstep(kMouthY + 0.006, kMouthY + 0.009, y) *
                            (1.0 - smoothstep(kNoseBaseY - 0.004, kNoseBaseY, y));
    d += phil_env * (-0.0011 * std::exp(-x * x / 1.1e-5) +
                     0.0006 * std::exp(-std::pow((ax - 0.0052) / 0.0022, 2)));
    const double lat = std::pow(std::max(0.0, 1.0 - std::pow(ax / (kMouthCorner + 0.002), 2)), 0.5);
    if (y >= kMouthY) {
        const double hb = upper_border_height(x);
        const double v = (y - kMouthY) / std::max(hb, 1e-4);
        const double l = v <= 1 ? 0.55 + 0.45 * std::sin(kPi * v)
                                : 0.55 * std::exp(-std::pow((y - kMouthY - hb) / 0.0016, 2));
        d += 0.0036 * l * lat;
    } else {
        const double hb = lower_border_depth(x);
        const double v = (kMouthY - y) / std::max(hb, 1e-4);
        const double l = v <= 1 ? 0.55 + 0.45 * std::sin(kPi * v)
                                : 0.55 * std::exp(-std::pow((kMouthY - hb - y) / 0.002, 2));
        d += 0.0046 * l * lat;
    }
    d -= 0.0028 * bump(x, y - (kMouthY - 0.020), 0.020, 0.0065);
    d -= 0.0022 * bump(ax - kMouthCorner - 0.002, y - kMouthY, 0.006, 0.007);
    d += 0.0055 * bump(x, y + 0.072, 0.018, 0.014);
    return d;
}

struct SkinParams {
    std::array<double, 2> eye_theta{};  // slit rows (same row for both eyes)
    double mouth_theta = 0;
    double eye_band = 0.16;  // warp half-band in theta (rad)
    // Column ranges of the slits, in phi.
    std::array<double, 2> eye_phi_a{}, eye_phi_b{};
    std::array<double, 2> eye_x_centre{};
};

/// The face point (blank + relief, no eye/mouth special cases) in direction (phi, theta).
P3 face_point(double phi, double theta) {
    const P3 b = blank_point(direction(phi, theta));
    const double wf = smoothstep(0.0, 0.045, b.z);
    P3 p = b;
    if (wf > 0) {
        p.z += wf * face_relief(b.x, b.y);
    }
    // Hair cap: a few millimetres of volume above the hairline.
    return p;
}

/// Height of the hairline at longitude phi: a rounded front (no corners), receding at the
/// temples, down in front of the ears and to the nape.
double hairline_y(double phi) {
    const double a = std::abs(phi);
    if (a < 1.45) {
        return 0.098 - 0.052 * std::pow(smoothstep(0.0, 1.45, a), 1.3);
    }
    return 0.046 - 0.082 * smoothstep(1.45, 2.6, a);
}
constexpr double kHairThickness = 0.006;

/// Signed distance (m, positive inside) to the arched band of a brow above each eye: thick
/// medially, thin at the tail, rounded ends.
double brow_field(double x, double y) {
    const double ax = std::abs(x);
    const double u = std::clamp((ax - 0.009) / 0.051, 0.0, 1.0);
    const double centre = 0.0475 + 0.009 * std::sin(kPi * std::pow(u, 0.8)) - 0.004 * u * u;
    const double half = 0.0042 * (1 - 0.55 * u) + 0.0008;
    const double across = half - std::abs(y - centre);
    const double along = std::min(ax - 0.010, 0.060 - ax);
    return std::min(across, along);
}

// Width (m) over which a detail field goes from 0 to 1; the shader's smoothstep sharpens it.
constexpr double kHairEdge = 0.005, kBrowEdge = 0.0035;

/// The per-vertex detail fields of FaceMesh::detail for a skin point: hair coverage and brow
/// density, 0.5 on the border and linear in the distance to it (clamped), so that they
/// interpolate across triangles like a distance and the edge does not follow the grid.
std::array<float, 2> detail_fields(P3 p) {
    const double phi = std::atan2(p.x - kRayOrigin.x, p.z - kRayOrigin.z);
    const double hair = 0.5 + (p.y - hairline_y(phi) - 0.001) / kHairEdge;
    double brow = -1.0;
    if (p.z > 0.03) {
        brow = 0.5 + brow_field(p.x, p.y) / kBrowEdge;
    }
    return {static_cast<float>(std::clamp(hair, -1.0, 2.0)),
            static_cast<float>(std::clamp(brow, -1.0, 2.0))};
}
// Skin columns round the head, and the layout whose eye and mouth columns they keep
// (make_skin_columns); face rows (brow to chin), radians apart.
constexpr int kSkinColumns = 52;
constexpr int kShapedOnColumns = 76;
constexpr double kFaceRowStep = 0.030;

struct Builder {
    FaceMesh mesh;
    std::uint32_t add(P3 p, Part part) {
        mesh.positions.push_back(static_cast<float>(p.x));
        mesh.positions.push_back(static_cast<float>(p.y));
        mesh.positions.push_back(static_cast<float>(p.z));
        mesh.parts.push_back(part);
        return static_cast<std::uint32_t>(mesh.parts.size() - 1);
    }
    P3 pos(std::uint32_t v) const {
        return {mesh.positions[v * 3], mesh.positions[v * 3 + 1], mesh.positions[v * 3 + 2]};
    }
    void set_pos(std::uint32_t v, P3 p) {
        mesh.positions[v * 3] = static_cast<float>(p.x);
        mesh.positions[v * 3 + 1] = static_cast<float>(p.y);
        mesh.positions[v * 3 + 2] = static_cast<float>(p.z);
    }
    void tri(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        if (a == b || b == c || a == c) {
            return;
        }
        mesh.indices.insert(mesh.indices.end(), {a, b, c});
    }
    /// Triangle wound so that its normal points along `outward`.
    void tri_facing(std::uint32_t a, std::uint32_t b, std::uint32_t c, P3 outward) {
        const P3 n = cross(pos(b) - pos(a), pos(c) - pos(a));
        if (dot(n, outward) < 0) {
            std::swap(b, c);
        }
        tri(a, b, c);
    }
    void set_fp(const char* id, std::uint32_t v) {
        const auto idx = fap::feature_point_index(fap::fp(id));
        FAP_REQUIRE(idx.has_value(), "unknown feature point " << id);
        mesh.feature_vertex[static_cast<std::size_t>(*idx)] = static_cast<std::int32_t>(v);
    }
};

// ---------------------------------------------------------------------------------------------
// Skin grid: longitude columns (phi, denser at the front) x latitude rows (theta, denser over the
// face), a pole at the crown and one at the bottom of the neck. The eye and mouth slits lie on
// rows; their interior vertices are duplicated so each side has its own copy.

std::vector<double> make_columns(int n) {
    std::vector<double> phi(static_cast<std::size_t>(n));
    constexpr double a = 0.36;  // relative density at the front
    for (int i = 0; i < n; ++i) {
        const double s = -1.0 + 2.0 * i / n;
        phi[static_cast<std::size_t>(i)] = kPi * s * (a + (1 - a) * s * s);
    }
    return phi;
}

void append_segment(std::vector<double>& rows, double from, double to, double step) {
    const int n = std::max(1, static_cast<int>(std::ceil(std::abs(to - from) / step)));
    for (int k = 1; k <= n; ++k) {
        rows.push_back(from + (to - from) * k / n);
    }
}

/// theta such that face_point(phi, theta).y == y (monotone in the face area).
double theta_for_height(double phi, double y) {
    double lo = -1.2, hi = 1.2;
    for (int i = 0; i < 50; ++i) {
        const double m = 0.5 * (lo + hi);
        (face_point(phi, m).y < y ? lo : hi) = m;
    }
    return 0.5 * (lo + hi);
}

struct SkinGrid {
    std::vector<double> phi, theta;
    int eye_row = 0, mouth_row = 0;
    std::vector<std::uint32_t> vid;         // [row * ncols + col], the "upper" copy on slit rows
    std::vector<std::uint32_t> lower_copy;  // same layout, the lower copy (== vid off slits)
    std::vector<char> row_coarse;           // row also exists on the coarse columns
    double phi_fine = 0.95;                 // columns with |phi| below this carry every row
    std::array<int, 2> eye_col_a{}, eye_col_b{}, eye_col_c{};
    int mouth_col_a = 0, mouth_col_b = 0, mouth_col_c = 0;
    std::array<double, 2> eye_x_col_c{};
    int ncols() const { return static_cast<int>(phi.size()); }
    /// Whether vertex (row, col) exists: the sides and back of the head skip most face rows.
    bool active(int row, int col) const {
        const auto c = static_cast<std::size_t>(((col % ncols()) + ncols()) % ncols());
        return row_coarse[static_cast<std::size_t>(row)] != 0 || std::abs(phi[c]) < phi_fine;
    }
    std::uint32_t at(int row, int col, bool lower) const {
        const auto k =
                static_cast<std::size_t>(row * ncols() + ((col % ncols()) + ncols()) % ncols());
        return lower ? lower_copy[k] : vid[k];
    }
};

int nearest_column(const std::vector<double>& phi, double row_theta, double x) {
    int best = 0;
    double best_d = 1e9;
    for (int i = 0; i < static_cast<int>(phi.size()); ++i) {
        if (std::abs(phi[static_cast<std::size_t>(i)]) > 1.2) {
            continue;
        }
        const double d = std::abs(face_point(phi[static_cast<std::size_t>(i)], row_theta).x - x);
        if (d < best_d) {
            best_d = d;
            best = i;
        }
    }
    return best;
}

// The skin's columns: kSkinColumns spread by make_columns, except that the columns of the eye
// slits' corners and centres and of the mouth's inner and outer corners and centre are those of
// the 76-column layout the slits, lids and lips were shaped on: their feature points stay where
// they were when the face had 76 columns (14.3k triangles), at three quarters of the triangles.
std::vector<double> make_skin_columns(double th_eye, double th_mouth) {
    const std::vector<double> shaped_on = make_columns(kShapedOnColumns);
    std::vector<double> phi;
    const auto keep = [&](int c) { phi.push_back(shaped_on[static_cast<std::size_t>(c)]); };
    for (const double sx : {1.0, -1.0}) {
        for (const double x :
             {sx * kEyeX - kEyeHalfWidth, sx * kEyeX, sx * kEyeX + kEyeHalfWidth}) {
            keep(nearest_column(shaped_on, th_eye, x));
        }
    }
    const int mouth_a = nearest_column(shaped_on, th_mouth, -kMouthCorner);
    const int mouth_b = nearest_column(shaped_on, th_mouth, kMouthCorner);
    for (const int c :
         {mouth_a - 1, mouth_a, nearest_column(shaped_on, th_mouth, 0.0), mouth_b, mouth_b + 1}) {
        keep(c);
    }
    const std::size_t kept = phi.size();
    // A spread column within half its spacing of a kept one would make a sliver strip.
    const std::vector<double> spread = make_columns(kSkinColumns);
    for (std::size_t i = 0; i < spread.size(); ++i) {
        const double half = 0.5 * (i + 1 < spread.size() ? spread[i + 1] - spread[i]
                                                         : spread[i] - spread[i - 1]);
        const bool near_kept =
                std::any_of(phi.begin(), phi.begin() + static_cast<std::ptrdiff_t>(kept),
                            [&](double k) { return std::abs(k - spread[i]) < half; });
        if (!near_kept) {
            phi.push_back(spread[i]);
        }
    }
    std::sort(phi.begin(), phi.end());
    phi.erase(std::unique(phi.begin(), phi.end()), phi.end());  // a column kept twice: no strip
    return phi;
}

double falloff(double t) {  // 1 at 0, 0 at 1, flat at both ends
    t = clamp01(t);
    return (1 - t) * (1 - t) * (1 + 2 * t);
}

double blank_front_z(double x, double y) {
    double lo = -0.05, hi = 0.2;  // inside at lo, outside at hi
    for (int i = 0; i < 40; ++i) {
        const double m = 0.5 * (lo + hi);
        (blank_field({x, y, m}) < 0 ? lo : hi) = m;
    }
    return 0.5 * (lo + hi);
}

struct Eyes {
    std::array<P3, 2> centre;  // 0 = left (+x)
};

Eyes make_eyes() {
    Eyes e;
    const double z = blank_front_z(kEyeX, kEyeY) + face_relief(kEyeX, kEyeY) - kLidRadius + 0.0016;
    e.centre[0] = {kEyeX, kEyeY, z};
    e.centre[1] = {-kEyeX, kEyeY, z};
    return e;
}

/// The skin point for grid column `col` at latitude `theta` on side `side` (+1 above a slit,
/// -1 below, 0 elsewhere).
P3 skin_point(const SkinGrid& g, const Eyes& eyes, int col, double theta, double side) {
    const double phi = g.phi[static_cast<std::size_t>(col)];
    const auto eye = static_cast<std::size_t>(phi > 0 ? 0 : 1);
    const double eye_theta = g.theta[static_cast<std::size_t>(g.eye_row)];
    constexpr double kBand = 0.17;
    double th = theta;
    double k_eye = 0.0;
    double x_col = 0.0;
    if (col > g.eye_col_a[eye] - 3 && col < g.eye_col_b[eye] + 3) {
        const double pa = g.phi[static_cast<std::size_t>(g.eye_col_a[eye])];
        const double pb = g.phi[static_cast<std::size_t>(g.eye_col_b[eye])];
        const double u = std::clamp(2 * (phi - pa) / (pb - pa) - 1, -1.0, 1.0);
        const P3 slit = face_point(phi, eye_theta);
        const double h =
                kIrisHalf / norm(slit - kRayOrigin) * std::pow(std::max(0.0, 1 - u * u), 0.62);
        k_eye = falloff(std::abs(theta - eye_theta) / kBand);
        th = theta + side * h * k_eye;
        x_col = slit.x;
    }
    P3 p = face_point(phi, th);
    // Eyelids: near the opening the skin lies on a sphere around the eyeball centre; within the
    // slit band the column keeps one x so both lid margins of a column meet by a rotation about x.
    const P3 e = eyes.centre[eye];
    if (std::abs(phi) < 1.0) {
        const double x = p.x + (x_col - p.x) * k_eye;
        const double wl = 1.0 - smoothstep(kLidRadius * 0.80, kLidRadius * 1.02,
                                           std::hypot(x - e.x, p.y - e.y));
        if (wl > 0) {
            const double q =
                    kLidRadius * kLidRadius - (x - e.x) * (x - e.x) - (p.y - e.y) * (p.y - e.y);
            const P3 lid{x, p.y, e.z + std::sqrt(std::max(q, 0.0))};
            p = mix(p, lid, wl);
            p.x = x;
        }
    }
    // Hair cap.
    const double hair = smoothstep(-0.004, 0.008, p.y - hairline_y(phi));
    if (hair > 0) {
        p = p + normalized(p - kRayOrigin) * (kHairThickness * hair);
    }
    return p;
}

SkinGrid build_skin(Builder& b, const Eyes& eyes) {
    SkinGrid g;
    const double phi_eye = std::atan2(kEyeX, 0.08);
    const double th_eye = theta_for_height(phi_eye, kEyeY);
    const double th_mouth = theta_for_height(0.0, kMouthY);
    g.phi = make_skin_columns(th_eye, th_mouth);
    const double th_brow = theta_for_height(0.0, 0.075);
    const double th_chin = theta_for_height(0.0, -0.095);
    // Face rows are fine only on the front columns; every third of them (and the crown and neck
    // rows) continue round the back, which keeps the triangle count down where nothing shows.
    std::vector<double> rows{kPi / 2};
    append_segment(rows, kPi / 2, th_brow, 0.12);
    const std::size_t first_face = rows.size();
    append_segment(rows, th_brow, th_eye, kFaceRowStep);
    g.eye_row = static_cast<int>(rows.size()) - 1;
    append_segment(rows, th_eye, th_mouth, kFaceRowStep);
    g.mouth_row = static_cast<int>(rows.size()) - 1;
    append_segment(rows, th_mouth, th_chin, kFaceRowStep);
    const std::size_t last_face = rows.size() - 1;
    append_segment(rows, th_chin, -kPi / 2 + 0.05, 0.12);
    rows.push_back(-kPi / 2);
    g.row_coarse.assign(rows.size(), 1);
    for (std::size_t r = first_face; r < last_face; ++r) {
        g.row_coarse[r] = (r - first_face) % 3 == 0 ? 1 : 0;
    }
    g.theta = rows;
    for (int eye = 0; eye < 2; ++eye) {
        const double sx = eye == 0 ? 1.0 : -1.0;
        const auto e = static_cast<std::size_t>(eye);
        const int c0 = nearest_column(g.phi, th_eye, sx * kEyeX - kEyeHalfWidth);
        const int c1 = nearest_column(g.phi, th_eye, sx * kEyeX + kEyeHalfWidth);
        g.eye_col_a[e] = std::min(c0, c1);
        g.eye_col_b[e] = std::max(c0, c1);
        g.eye_col_c[e] = nearest_column(g.phi, th_eye, sx * kEyeX);
    }
    g.mouth_col_a = nearest_column(g.phi, th_mouth, -kMouthCorner);
    g.mouth_col_b = nearest_column(g.phi, th_mouth, kMouthCorner);
    g.mouth_col_c = nearest_column(g.phi, th_mouth, 0.0);
    (void)eyes;

    const int nc = g.ncols(), nr = static_cast<int>(rows.size());
    g.vid.assign(static_cast<std::size_t>(nc * nr), 0);
    g.lower_copy = g.vid;
    auto in_slit = [&](int row, int col) {
        if (row == g.mouth_row) {
            return col > g.mouth_col_a && col < g.mouth_col_b;
        }
        if (row == g.eye_row) {
            for (std::size_t e = 0; e < 2; ++e) {
                if (col > g.eye_col_a[e] && col < g.eye_col_b[e]) {
                    return true;
                }
            }
        }
        return false;
    };
    // Poles are single vertices.
    const std::uint32_t top = b.add(skin_point(g, eyes, nc / 2, kPi / 2, 0), Part::Skin);
    const std::uint32_t bottom = b.add(skin_point(g, eyes, nc / 2, -kPi / 2, 0), Part::Skin);
    for (int r = 0; r < nr; ++r) {
        for (int c = 0; c < nc; ++c) {
            const auto k = static_cast<std::size_t>(r * nc + c);
            if (!g.active(r, c)) {
                g.vid[k] = g.lower_copy[k] = kNoVertex;
                continue;
            }
            if (r == 0 || r == nr - 1) {
                g.vid[k] = g.lower_copy[k] = r == 0 ? top : bottom;
                continue;
            }
            const double th = rows[static_cast<std::size_t>(r)];
            const double ref = rows[static_cast<std::size_t>(g.eye_row)];
            const double side = th > ref ? 1.0 : (th < ref ? -1.0 : 0.0);
            if (in_slit(r, c)) {
                g.vid[k] = b.add(skin_point(g, eyes, c, th, +1.0), Part::Skin);
                g.lower_copy[k] = b.add(skin_point(g, eyes, c, th, -1.0), Part::Skin);
            } else {
                g.vid[k] = g.lower_copy[k] = b.add(skin_point(g, eyes, c, th, side), Part::Skin);
            }
        }
    }
    // Strips between neighbouring columns, zipped along their active rows (a plain quad grid
    // where both carry every row). A slit vertex uses its lower copy in triangles that extend
    // below its row, its upper copy otherwise.
    std::vector<int> ra, rb;
    for (int c = 0; c < nc; ++c) {
        const int c1 = (c + 1) % nc;
        ra.clear();
        rb.clear();
        for (int r = 0; r < nr; ++r) {
            if (g.active(r, c)) {
                ra.push_back(r);
            }
            if (g.active(r, c1)) {
                rb.push_back(r);
            }
        }
        std::size_t i = 0, j = 0;
        while (i + 1 < ra.size() || j + 1 < rb.size()) {
            const bool advance_a =
                    j + 1 == rb.size() || (i + 1 < ra.size() && ra[i + 1] <= rb[j + 1]);
            if (advance_a) {
                b.tri(g.at(ra[i], c, true), g.at(ra[i + 1], c, false),
                      g.at(rb[j], c1, rb[j] < ra[i + 1]));
                ++i;
            } else {
                b.tri(g.at(ra[i], c, ra[i] < rb[j + 1]), g.at(rb[j + 1], c1, false),
                      g.at(rb[j], c1, true));
                ++j;
            }
        }
    }
    return g;
}

void add_band(Builder& b, P3 centre, double radius, double a0, double a1, int rings, int segs,
              Part part) {
    // Spherical band between polar angles a0 and a1 around +z (a0 == 0: a cap with a pole).
    std::vector<std::uint32_t> ids;
    const int first = a0 <= 0 ? 1 : 0;
    std::uint32_t pole = 0;
    if (first == 1) {
        pole = b.add(centre + P3{0, 0, radius}, part);
    }
    for (int r = first; r <= rings; ++r) {
        const double a = a0 + (a1 - a0) * r / rings;
        for (int s = 0; s < segs; ++s) {
            const double t = 2 * kPi * s / segs;
            ids.push_back(b.add(
                    centre + P3{std::sin(a) * std::cos(t), std::sin(a) * std::sin(t), std::cos(a)} *
                                     radius,
                    part));
        }
    }
    auto id = [&](int r, int s) {
        return ids[static_cast<std::size_t>((r - first) * segs + (s % segs))];
    };
    for (int s = 0; s < segs; ++s) {
        if (first == 1) {
            b.tri_facing(pole, id(1, s), id(1, s + 1), {0, 0, 1});
        }
    }
    for (int r = first; r < rings; ++r) {
        for (int s = 0; s < segs; ++s) {
            const P3 out = b.pos(id(r, s)) - centre;
            b.tri_facing(id(r, s), id(r + 1, s), id(r, s + 1), out);
            b.tri_facing(id(r + 1, s), id(r + 1, s + 1), id(r, s + 1), out);
        }
    }
}

/// Mouth bag: rings behind the lip slit closing into a sack; the upper half continues the upper
/// lip, the lower half the lower lip, so the mouth is one watertight surface with the skin.
struct MouthBag {
    std::vector<std::uint32_t> upper_ring1, lower_ring1;
};

MouthBag build_mouth_bag(Builder& b, const SkinGrid& g) {
    constexpr int kRings = 9;
    constexpr double kDepth = 0.021, kUp = 0.012, kDown = 0.017;
    const int ca = g.mouth_col_a, cb = g.mouth_col_b, r = g.mouth_row;
    const int n = cb - ca;  // columns ca..cb, corners at both ends
    std::vector<std::vector<std::uint32_t>> up(kRings + 1), lo(kRings + 1);
    for (int c = ca; c <= cb; ++c) {
        up[0].push_back(g.at(r, c, false));
        lo[0].push_back(g.at(r, c, true));
    }
    for (int k = 1; k <= kRings; ++k) {
        const double psi = kPi * k / kRings;
        for (int i = 0; i <= n; ++i) {
            const P3 rim_u = b.pos(up[0][static_cast<std::size_t>(i)]);
            const P3 rim_l = b.pos(lo[0][static_cast<std::size_t>(i)]);
            const bool corner = i == 0 || i == n;
            const double widen =
                    1.0 + 0.10 * std::pow(std::sin(psi), 2) * smoothstep(0.2, 0.6, psi / kPi);
            const double dz = -kDepth * (1 - std::cos(psi));
            const Part part = k == 1 ? Part::Lips : Part::MouthInside;
            const auto lat =
                    std::sqrt(std::max(0.0, 1.0 - std::pow(rim_u.x / (kMouthCorner + 0.004), 2)));
            // Depth first near the lips (the bag must stay behind the lip skin), height later.
            const double open = std::sin(psi) * smoothstep(0.0, 0.45, psi / kPi) *
                                (lat + (1 - lat) * smoothstep(0.3, 0.7, psi / kPi));
            const P3 pu{rim_u.x * widen, rim_u.y + kUp * open, rim_u.z + dz};
            const P3 pl{rim_l.x * widen, rim_l.y - kDown * open, rim_l.z + dz};
            if (corner || k == kRings) {
                const std::uint32_t v =
                        b.add(corner ? P3{rim_u.x * widen, rim_u.y, rim_u.z + dz} : pu, part);
                up[static_cast<std::size_t>(k)].push_back(v);
                lo[static_cast<std::size_t>(k)].push_back(v);
            } else {
                up[static_cast<std::size_t>(k)].push_back(b.add(pu, part));
                lo[static_cast<std::size_t>(k)].push_back(b.add(pl, part));
            }
        }
    }
    // Winding continues the skin's: the upper half is "below" the upper lip, the lower half
    // "above" the lower lip.
    for (int k = 0; k < kRings; ++k) {
        const auto& u0 = up[static_cast<std::size_t>(k)];
        const auto& u1 = up[static_cast<std::size_t>(k + 1)];
        const auto& l0 = lo[static_cast<std::size_t>(k)];
        const auto& l1 = lo[static_cast<std::size_t>(k + 1)];
        for (std::size_t i = 0; i + 1 < u0.size(); ++i) {
            b.tri(u0[i], u1[i], u0[i + 1]);
            b.tri(u1[i], u1[i + 1], u0[i + 1]);
            b.tri(l1[i], l0[i], l1[i + 1]);
            b.tri(l0[i], l0[i + 1], l1[i + 1]);
        }
    }
    return {up[1], lo[1]};
}

/// Upper or lower tooth row: a closed tube along a dental arch, tooth by tooth. Each tooth's
/// labial face bulges between two boundaries where the tube folds back into a narrow gap and its
/// biting edge notches, so that the rows read as separate teeth (the renderer darkens the gaps,
/// which lie behind their neighbours) instead of one white band.
void build_teeth(Builder& b, bool upper, double z_front, double y_edge, double height) {
    constexpr double kArchX = 0.0235, kArchZ = 0.030, kMaxT = 1.45;
    const Part part = upper ? Part::UpperTeeth : Part::LowerTeeth;
    const double sgn = upper ? 1.0 : -1.0;    // root direction
    const double scale = upper ? 1.0 : 0.93;  // lower arch sits inside the upper one
    // The arch, densely: its points, outward normals and arc length from the midline (x = 0).
    constexpr int kDense = 600;
    std::vector<P3> arch, out;
    std::vector<double> arc;
    for (int i = 0; i <= kDense; ++i) {
        const double t = kMaxT * i / kDense;
        arch.push_back({scale * kArchX * std::sin(t) * (1 + 0.5 * t / kMaxT), 0.0,
                        z_front - scale * kArchZ * (1 - std::cos(t))});
        out.push_back(normalized({std::sin(t) * kArchZ, 0.0, std::cos(t) * kArchX}));
        arc.push_back(i == 0 ? 0.0 : arc.back() + norm(arch[i] - arch[i - 1]));
    }
    const auto at_arc = [&](double s, P3& p, P3& n) {
        const auto it = std::lower_bound(arc.begin(), arc.end(), s);
        const std::size_t j = std::clamp<std::size_t>(static_cast<std::size_t>(it - arc.begin()), 1,
                                                      arc.size() - 1);
        const double f = clamp01((s - arc[j - 1]) / std::max(1e-12, arc[j] - arc[j - 1]));
        p = arch[j - 1] * (1 - f) + arch[j] * f;
        n = normalized(out[j - 1] * (1 - f) + out[j] * f);
    };
    // Tooth widths from the midline (incisors, lateral, canine, premolars, molars), metres.
    constexpr std::array<double, 7> kWidths{0.0085, 0.0066, 0.0076, 0.007, 0.007, 0.010, 0.010};
    const double narrow = upper ? 1.0 : 0.8;
    // Stations of one side, from the midline out: (arc length, kind) with kind 0 a gap between
    // two teeth (the midline one included), 1 a tooth's shoulder, 2 the middle of its face.
    struct Station {
        double s;
        int kind;
    };
    std::vector<Station> side;
    double acc = 0.0;
    for (const double w0 : kWidths) {
        const double w = w0 * narrow;
        if (acc + w > arc.back()) {
            break;
        }
        side.push_back({acc, 0});
        side.push_back({acc + 0.16 * w, 1});
        side.push_back({acc + 0.5 * w, 2});
        side.push_back({acc + 0.84 * w, 1});
        acc += w;
    }
    side.push_back({acc, 0});
    // Both sides: the right one (-x) mirrored, from its far end to the midline, then the left.
    std::vector<std::pair<Station, double>> stations;  // station, x sign
    for (std::size_t i = side.size(); i-- > 1;) {
        stations.emplace_back(side[i], -1.0);
    }
    for (const Station& st : side) {
        stations.emplace_back(st, 1.0);
    }
    std::vector<std::array<std::uint32_t, 4>> sec;
    std::vector<P3> centres;
    std::size_t incisor = 0;  // the section of the left central incisor's middle
    for (const auto& [st, sx] : stations) {
        P3 p{}, n{};
        at_arc(st.s, p, n);
        p.x *= sx;
        n.x *= sx;
        const double front_mass = 1.0 - smoothstep(0.012, 0.03, st.s);  // incisors are thin
        const double thick = 0.0055 + 0.004 * (1 - front_mass);
        // Gaps fold 1.1 mm back and notch the edge 0.9 mm; a face bulges 0.35 mm forward.
        const double recess = st.kind == 0 ? -0.0011 : st.kind == 2 ? 0.00035 : 0.0;
        const double notch = st.kind == 0 ? 0.0009 : st.kind == 1 ? 0.0002 : 0.0;
        const P3 f = p + n * recess;
        const P3 back = p - n * thick;
        const P3 edge_back = p - n * (thick * (0.35 + 0.5 * (1 - front_mass)));
        const double edge = y_edge + sgn * (notch + 0.0012 * (1 - front_mass));
        const double root = y_edge + sgn * height;
        if (sx > 0 && st.kind == 2 && incisor == 0) {
            incisor = sec.size();
        }
        sec.push_back({b.add({f.x, root, f.z}, part), b.add({f.x, edge, f.z}, part),
                       b.add({edge_back.x, edge, edge_back.z}, part),
                       b.add({back.x, root, back.z}, part)});
        centres.push_back((p - n * 0.003) + P3{0, y_edge + sgn * height * 0.5, 0});
    }
    for (std::size_t i = 0; i + 1 < sec.size(); ++i) {
        for (std::size_t k = 0; k < 4; ++k) {
            const std::size_t k1 = (k + 1) % 4;
            const P3 o = b.pos(sec[i][k]) - (centres[i] + centres[i + 1]) * 0.5;
            b.tri_facing(sec[i][k], sec[i + 1][k], sec[i][k1], o);
            b.tri_facing(sec[i + 1][k], sec[i + 1][k1], sec[i][k1], o);
        }
    }
    for (const std::size_t i : {std::size_t{0}, sec.size() - 1}) {
        const std::size_t j = i == 0 ? 1 : i - 1;
        const P3 o = centres[i] - centres[j];
        b.tri_facing(sec[i][0], sec[i][1], sec[i][2], o);
        b.tri_facing(sec[i][0], sec[i][2], sec[i][3], o);
    }
    // Feature points at the middle of the left central incisor.
    if (upper) {
        b.set_fp("9.8", sec[incisor][0]);
        b.set_fp("9.10", sec[incisor][1]);
    } else {
        b.set_fp("9.9", sec[incisor][0]);
        b.set_fp("9.11", sec[incisor][1]);
    }
}

void build_tongue(Builder& b, P3 tip) {
    constexpr int kRings = 10, kSegs = 14;
    constexpr double kHalfW = 0.020, kLen = 0.042, kThick = 0.0075;
    const P3 c{tip.x, tip.y - 0.0015, tip.z - kLen};
    std::vector<std::uint32_t> ids;
    // Long axis along z: rings from the tip (front) to the root (back).
    const std::uint32_t front = b.add(c + P3{0, 0, kLen}, Part::Tongue);
    for (int r = 1; r < kRings; ++r) {
        const double a = kPi * r / kRings;
        const double rad = std::sin(a);
        for (int s = 0; s < kSegs; ++s) {
            const double t = 2 * kPi * s / kSegs;
            const double sy = std::sin(t);
            const double flat = sy < 0 ? 0.55 : 1.0;  // flatter underside
            ids.push_back(b.add(c + P3{kHalfW * rad * std::cos(t), kThick * rad * sy * flat,
                                       kLen * std::cos(a)},
                                Part::Tongue));
        }
    }
    const std::uint32_t back = b.add(c + P3{0, 0, -kLen}, Part::Tongue);
    auto id = [&](int r, int s) {
        return ids[static_cast<std::size_t>((r - 1) * kSegs + s % kSegs)];
    };
    for (int s = 0; s < kSegs; ++s) {
        b.tri_facing(front, id(1, s), id(1, s + 1), {0, 0, 1});
        b.tri_facing(back, id(kRings - 1, s), id(kRings - 1, s + 1), {0, 0, -1});
    }
    for (int r = 1; r + 1 < kRings; ++r) {
        for (int s = 0; s < kSegs; ++s) {
            const P3 out = b.pos(id(r, s)) - P3{c.x, c.y, b.pos(id(r, s)).z};
            b.tri_facing(id(r, s), id(r + 1, s), id(r, s + 1), out);
            b.tri_facing(id(r + 1, s), id(r + 1, s + 1), id(r, s + 1), out);
        }
    }
    b.set_fp("6.1", front);
    b.set_fp("6.2", id(kRings / 2, kSegs / 4));      // top centre of the body
    b.set_fp("6.3", id(kRings / 2 - 2, 0));          // left border (+x)
    b.set_fp("6.4", id(kRings / 2 - 2, kSegs / 2));  // right border
}

/// Left ear (+x), mirrored for the right: a closed shell, helix rim, antihelix and concha.
void build_ear(Builder& b, bool left) {
    constexpr int kRadial = 6, kAround = 20;
    constexpr double kHalfH = 0.030, kHalfW = 0.0165;
    const double sx = left ? 1.0 : -1.0;
    const P3 o{sx * 0.0715, 0.010, -0.010};
    const double tilt = 0.22;  // long axis leans back
    const P3 ev{0, std::cos(tilt), -std::sin(tilt)};
    const P3 eu{0, std::sin(tilt), std::cos(tilt)};  // forward
    const P3 en{sx, 0, 0};
    auto outline = [&](double a) {
        const double s = std::sin(a);
        const double w = kHalfW * (s < 0 ? 1.0 - 0.35 * (-s) : 1.0);  // narrower lobe
        return std::array<double, 2>{w * std::cos(a), kHalfH * s};
    };
    auto front_h = [&](double rho, double a) {
        const double helix = 0.0042 * std::exp(-std::pow((rho - 0.9) / 0.09, 2));
        const double antihelix = 0.0018 * std::exp(-std::pow((rho - 0.58) / 0.1, 2));
        const double concha = -0.0045 * std::pow(std::max(0.0, 1.0 - rho / 0.5), 1.5);
        const double back_out = 0.011 * clamp01(-std::cos(a)) * rho;  // the back edge stands out
        const double lobe = std::sin(a) < -0.5 ? 0.5 : 1.0;
        return (helix * lobe + antihelix + concha) + back_out;
    };
    std::vector<std::uint32_t> front, back;
    const Part part = Part::Skin;
    const std::uint32_t fc = b.add(o + en * front_h(0.0, 0.0), part);
    const std::uint32_t bc = b.add(o + en * (-0.004), part);
    auto node = [&](int r, int k, bool f) {
        const double rho = static_cast<double>(r) / kRadial;
        const double a = 2 * kPi * k / kAround;
        const auto q = outline(a);
        const P3 in_plane = eu * (q[0] * rho) + ev * (q[1] * rho);
        const double h = f ? front_h(rho, a) : front_h(rho, a) - 0.0035 * (1 - rho * rho) - 0.001;
        return o + in_plane + en * (f ? h : std::min(h, -0.004 * (1 - rho) + 0.9 * h));
    };
    for (int r = 1; r <= kRadial; ++r) {
        for (int k = 0; k < kAround; ++k) {
            front.push_back(b.add(node(r, k, true), part));
            if (r < kRadial) {
                back.push_back(b.add(node(r, k, false), part));
            }
        }
    }
    auto fid = [&](int r, int k) {
        return front[static_cast<std::size_t>((r - 1) * kAround + k % kAround)];
    };
    auto bid = [&](int r, int k) {
        return r == kRadial ? fid(r, k)
                            : back[static_cast<std::size_t>((r - 1) * kAround + k % kAround)];
    };
    for (int k = 0; k < kAround; ++k) {
        b.tri_facing(fc, fid(1, k), fid(1, k + 1), en);
        b.tri_facing(bc, bid(1, k), bid(1, k + 1), en * -1.0);
    }
    for (int r = 1; r < kRadial; ++r) {
        for (int k = 0; k < kAround; ++k) {
            b.tri_facing(fid(r, k), fid(r + 1, k), fid(r, k + 1), en);
            b.tri_facing(fid(r + 1, k), fid(r + 1, k + 1), fid(r, k + 1), en);
            b.tri_facing(bid(r, k), bid(r + 1, k), bid(r, k + 1), en * -1.0);
            b.tri_facing(bid(r + 1, k), bid(r + 1, k + 1), bid(r, k + 1), en * -1.0);
        }
    }
    // Rim nodes by angle: 0 = front, kAround/4 = top, kAround/2 = back, 3/4 = lobe.
    auto rim = [&](double frac) {
        return fid(kRadial, static_cast<int>(std::lround(frac * kAround)) % kAround);
    };
    b.set_fp(left ? "10.1" : "10.2", rim(0.25));
    b.set_fp(left ? "10.3" : "10.4", rim(0.5));
    b.set_fp(left ? "10.5" : "10.6", rim(0.75));
    b.set_fp(left ? "10.7" : "10.8", rim(0.90));
    b.set_fp(left ? "10.9" : "10.10", rim(0.08));
}

/// Shoulders and chest, as in a video call: a superelliptic tube that starts inside the neck
/// (so no seam shows) and widens into sloping shoulders, open at both ends (the top is hidden
/// in the neck, the bottom below any framing).
void build_shoulders(Builder& b) {
    constexpr int kRows = 18, kCols = 48;
    constexpr double kTop = -0.135, kBottom = -0.42, kShoulder = -0.235;
    constexpr double kNeckline = 0.022, kNecklineHalfWidth = 0.055;  // metres
    std::vector<std::uint32_t> ids;
    for (int r = 0; r <= kRows; ++r) {
        const double t = static_cast<double>(r) / kRows;
        const double y = kTop + (kBottom - kTop) * (t * t * 0.6 + t * 0.4);  // finer at the top
        const double s = smoothstep(kTop - 0.005, kShoulder, y);
        const double half_w =
                0.046 + 0.166 * (1 - (1 - s) * (1 - s)) + 0.01 * smoothstep(kShoulder, kBottom, y);
        const double half_d = 0.044 + 0.072 * s;
        const double zc = -0.020 - 0.012 * s;
        for (int c = 0; c < kCols; ++c) {
            const double a = 2 * kPi * c / kCols;
            const double ca = std::cos(a), sa = std::sin(a);
            // Exponent 2/2.6: squarer than an ellipse, as shoulders are.
            const double x = half_w * std::copysign(std::pow(std::abs(sa), 0.77), sa);
            const double z = zc + half_d * std::copysign(std::pow(std::abs(ca), 0.77), ca);
            // A round neckline: the chest's front crest dips in the middle, so the neck shows
            // down into a U-shaped collar instead of being cut by one horizontal line.
            const double dip = kNeckline * std::exp(-std::pow(x / kNecklineHalfWidth, 2)) *
                               smoothstep(0.0, 0.3, ca) *
                               smoothstep(kShoulder - 0.08, kShoulder, y);
            ids.push_back(b.add({x, y - dip, z}, Part::Clothes));
        }
    }
    auto id = [&](int r, int c) { return ids[static_cast<std::size_t>(r * kCols + (c % kCols))]; };
    for (int r = 0; r < kRows; ++r) {
        for (int c = 0; c < kCols; ++c) {
            const P3 p = b.pos(id(r, c));
            const P3 out{p.x, 0, p.z + 0.02};
            b.tri_facing(id(r, c), id(r + 1, c), id(r, c + 1), out);
            b.tri_facing(id(r + 1, c), id(r + 1, c + 1), id(r, c + 1), out);
        }
    }
}

/// The back of the eye sockets: a head turned 15-30° looks through a corner of an eye slit
/// (which lies well in front of the eyeball, the inner one 24 mm from its centre) past the
/// eyeball into the head, where only the skin's culled back is. A plate behind each eyeball,
/// through its centre and facing forward, closes that view; nothing else ever shows it.
void build_eye_socket(Builder& b, P3 centre) {
    constexpr double kNasal = 0.030, kTemporal = 0.017, kHalfHeight = 0.013;  // m from the centre
    constexpr int kCols = 6, kRows = 3;
    const double dir = centre.x > 0 ? 1.0 : -1.0;  // +x is temporal for the left eye
    std::vector<std::uint32_t> ids;
    for (int r = 0; r <= kRows; ++r) {
        for (int c = 0; c <= kCols; ++c) {
            const double x = centre.x + dir * (-kNasal + (kNasal + kTemporal) * c / kCols);
            const double y = centre.y - kHalfHeight + 2 * kHalfHeight * r / kRows;
            ids.push_back(b.add({x, y, centre.z}, Part::EyeSockets));
        }
    }
    const auto id = [&](int r, int c) {
        return ids[static_cast<std::size_t>(r * (kCols + 1) + c)];
    };
    for (int r = 0; r < kRows; ++r) {
        for (int c = 0; c < kCols; ++c) {
            b.tri_facing(id(r, c), id(r + 1, c), id(r, c + 1), {0, 0, 1});
            b.tri_facing(id(r + 1, c), id(r + 1, c + 1), id(r, c + 1), {0, 0, 1});
        }
    }
}

FaceMesh build_head() {
    Builder b;
    const Eyes eyes = make_eyes();
    const SkinGrid g = build_skin(b, eyes);
    const std::size_t skin_end = b.mesh.parts.size();
    const int nc = g.ncols();
    auto col_of_x = [&](int row, double x) {
        return nearest_column(g.phi, g.theta[static_cast<std::size_t>(row)], x);
    };
    (void)col_of_x;

    // ---- Parts of the skin: lips, lids, brows, hair. ----
    for (std::size_t v = 0; v < skin_end; ++v) {
        const P3 p = b.pos(static_cast<std::uint32_t>(v));
        if (p.z < 0.03) {
            const double phi = std::atan2(p.x - kRayOrigin.x, p.z - kRayOrigin.z);
            if (p.y > hairline_y(phi) + 0.001) {
                b.mesh.parts[v] = Part::Hair;
            }
            continue;
        }
        const double phi = std::atan2(p.x - kRayOrigin.x, p.z - kRayOrigin.z);
        if (p.y > hairline_y(phi) + 0.001) {
            b.mesh.parts[v] = Part::Hair;
            continue;
        }
        const double ax = std::abs(p.x);
        if (ax < kMouthCorner + 0.0025 && p.y < kNoseBaseY - 0.004 && p.y > kMouthY - 0.016) {
            const bool up = p.y >= kMouthY;
            const double lim = up ? upper_border_height(p.x) : lower_border_depth(p.x);
            if (std::abs(p.y - kMouthY) <= lim + 0.0002) {
                b.mesh.parts[v] = Part::Lips;
                continue;
            }
        }
        if (brow_field(p.x, p.y) > 0.0) {  // the deformer's brow region; colour: detail fields
            b.mesh.parts[v] = Part::Brow;
        }
    }
    b.mesh.detail.assign(2 * b.mesh.parts.size(), -1.0f);
    for (std::size_t v = 0; v < skin_end; ++v) {
        const auto f = detail_fields(b.pos(static_cast<std::uint32_t>(v)));
        b.mesh.detail[2 * v] = f[0];
        b.mesh.detail[2 * v + 1] = f[1];
    }
    // Lids: skin within the slit band of each eye, above / below the slit.
    for (std::size_t e = 0; e < 2; ++e) {
        const P3 c = eyes.centre[e];
        for (int r = std::max(1, g.eye_row - 6); r <= g.eye_row + 6; ++r) {
            for (int col = g.eye_col_a[e] - 1; col <= g.eye_col_b[e] + 1; ++col) {
                for (const bool lower : {false, true}) {
                    const std::uint32_t v = g.at(r, col, lower);
                    const P3 p = b.pos(v);
                    if (std::hypot(p.x - c.x, p.y - c.y) > kLidRadius * 1.0 ||
                        b.mesh.parts[v] != Part::Skin) {
                        continue;
                    }
                    const bool up = r < g.eye_row || (r == g.eye_row && !lower);
                    if (r == g.eye_row && (col <= g.eye_col_a[e] || col >= g.eye_col_b[e])) {
                        continue;  // corners belong to both lids: leave them skin
                    }
                    b.mesh.parts[v] = e == 0 ? (up ? Part::UpperLeftLid : Part::LowerLeftLid)
                                             : (up ? Part::UpperRightLid : Part::LowerRightLid);
                }
            }
        }
    }
    for (int col = g.mouth_col_a; col <= g.mouth_col_b; ++col) {
        b.mesh.parts[g.at(g.mouth_row, col, false)] = Part::Lips;
        b.mesh.parts[g.at(g.mouth_row, col, true)] = Part::Lips;
    }

    // ---- Feature points on the skin. ----
    const int mr = g.mouth_row, er = g.eye_row;
    const int mc = g.mouth_col_c;
    b.set_fp("2.2", g.at(mr, mc, false));
    b.set_fp("2.3", g.at(mr, mc, true));
    b.set_fp("2.4", g.at(mr, g.mouth_col_b, false));
    b.set_fp("2.5", g.at(mr, g.mouth_col_a, false));
    b.set_fp("8.3", g.at(mr, g.mouth_col_b + 1, false));
    b.set_fp("8.4", g.at(mr, g.mouth_col_a - 1, false));
    const int ml = (mc + g.mouth_col_b) / 2, mrc = (mc + g.mouth_col_a) / 2;
    b.set_fp("2.6", g.at(mr, ml, false));
    b.set_fp("2.7", g.at(mr, mrc, false));
    b.set_fp("2.8", g.at(mr, ml, true));
    b.set_fp("2.9", g.at(mr, mrc, true));
    for (std::size_t e = 0; e < 2; ++e) {
        const int cc = g.eye_col_c[e];
        const bool left = e == 0;
        b.set_fp(left ? "3.1" : "3.2", g.at(er, cc, false));
        b.set_fp(left ? "3.3" : "3.4", g.at(er, cc, true));
        // Outer corner is the far-from-midline end of the slit.
        b.set_fp(left ? "3.7" : "3.12", g.at(er, left ? g.eye_col_b[e] : g.eye_col_a[e], false));
        b.set_fp(left ? "3.11" : "3.8", g.at(er, left ? g.eye_col_a[e] : g.eye_col_b[e], false));
        b.set_fp(left ? "3.13" : "3.14", g.at(er - 3, cc, false));
        b.set_fp(left ? "3.9" : "3.10", g.at(er + 3, cc, false));
    }
    // Nearest front skin vertex to a face-plane target.
    auto nearest_xy = [&](double x, double y, bool any_part = false) {
        std::uint32_t best = 0;
        double bd = 1e9;
        for (std::size_t v = 0; v < skin_end; ++v) {
            const P3 p = b.pos(static_cast<std::uint32_t>(v));
            const Part part = b.mesh.parts[v];
            if (p.z < 0.04 || (!any_part && part != Part::Skin && part != Part::Lips &&
                               part != Part::Brow && part != Part::Hair)) {
                continue;
            }
            const double d = std::hypot(p.x - x, p.y - y);
            if (d < bd) {
                bd = d;
                best = static_cast<std::uint32_t>(v);
            }
        }
        return best;
    };
    // Midline (column mc) extremes.
    std::uint32_t tip = 0, chin_boss = 0, menton = 0;
    double best_tip = -1, best_boss = -1, best_menton = 1e9;
    for (int r = 1; r + 1 < static_cast<int>(g.theta.size()); ++r) {
        const std::uint32_t v = g.at(r, mc, false);
        const P3 p = b.pos(v);
        if (p.y > -0.02 && p.y < 0.02 && p.z > best_tip) {
            best_tip = p.z;
            tip = v;
        }
        if (p.y > kMouthY - 0.05 && p.y < kMouthY - 0.022 && p.z > best_boss) {
            best_boss = p.z;
            chin_boss = v;
        }
    }
    // Menton: the lowest midline point still on the chin's front (not under the jaw).
    for (int r = 1; r + 1 < static_cast<int>(g.theta.size()); ++r) {
        const std::uint32_t v = g.at(r, mc, false);
        const P3 p = b.pos(v);
        if (p.y < b.pos(chin_boss).y && p.z > best_boss - 0.016 && p.y < best_menton) {
            best_menton = p.y;
            menton = v;
        }
    }
    b.set_fp("9.3", tip);
    b.set_fp("2.10", chin_boss);
    b.set_fp("2.1", menton);
    const double yb = b.pos(chin_boss).y;
    b.set_fp("2.11", nearest_xy(0.019, yb - 0.004));
    b.set_fp("2.12", nearest_xy(-0.019, yb - 0.004));
    // Jaw corners (gonion): nearest skin vertex in 3-D.
    auto nearest_3d = [&](P3 t) {
        std::uint32_t best = 0;
        double bd = 1e9;
        for (std::size_t v = 0; v < skin_end; ++v) {
            const double d = norm(b.pos(static_cast<std::uint32_t>(v)) - t);
            if (d < bd) {
                bd = d;
                best = static_cast<std::uint32_t>(v);
            }
        }
        return best;
    };
    b.set_fp("2.13", nearest_3d({0.052, -0.060, 0.000}));
    b.set_fp("2.14", nearest_3d({-0.052, -0.060, 0.000}));
    b.set_fp("4.1", nearest_xy(0.013, 0.0475));
    b.set_fp("4.2", nearest_xy(-0.013, 0.0475));
    b.set_fp("4.3", nearest_xy(0.031, 0.0605));
    b.set_fp("4.4", nearest_xy(-0.031, 0.0605));
    b.set_fp("4.5", nearest_xy(0.057, 0.050));
    b.set_fp("4.6", nearest_xy(-0.057, 0.050));
    b.set_fp("5.1", nearest_xy(0.047, -0.022));
    b.set_fp("5.2", nearest_xy(-0.047, -0.022));
    b.set_fp("5.3", nearest_xy(0.050, 0.004));
    b.set_fp("5.4", nearest_xy(-0.050, 0.004));
    b.set_fp("8.1", nearest_xy(0.0, kMouthY + upper_border_height(0.0)));
    b.set_fp("8.2", nearest_xy(0.0, kMouthY - lower_border_depth(0.0)));
    const double xm = 0.5 * (kMouthCorner + 0.002);
    b.set_fp("8.5", nearest_xy(xm, kMouthY + upper_border_height(xm)));
    b.set_fp("8.6", nearest_xy(-xm, kMouthY + upper_border_height(xm)));
    b.set_fp("8.7", nearest_xy(xm, kMouthY - lower_border_depth(xm)));
    b.set_fp("8.8", nearest_xy(-xm, kMouthY - lower_border_depth(xm)));
    b.set_fp("8.9", nearest_xy(-0.0055, kMouthY + upper_border_height(0.0055)));
    b.set_fp("8.10", nearest_xy(0.0055, kMouthY + upper_border_height(0.0055)));
    b.set_fp("9.1", nearest_xy(0.0145, -0.0125));
    b.set_fp("9.2", nearest_xy(-0.0145, -0.0125));
    b.set_fp("9.4", nearest_xy(-0.0175, -0.0145));
    b.set_fp("9.5", nearest_xy(0.0175, -0.0145));
    b.set_fp("9.6", nearest_xy(-0.0068, 0.022));
    b.set_fp("9.7", nearest_xy(0.0068, 0.022));
    b.set_fp("9.12", nearest_xy(0.0, 0.008));
    b.set_fp("9.13", nearest_xy(0.0095, 0.005));
    b.set_fp("9.14", nearest_xy(-0.0095, 0.005));
    b.set_fp("9.15", nearest_xy(0.0, kNoseBaseY));
    b.set_fp("11.1", nearest_xy(0.0, hairline_y(0.0)));
    b.set_fp("11.2", nearest_xy(-0.046, hairline_y(-0.55) - 0.001));
    b.set_fp("11.3", nearest_xy(0.046, hairline_y(0.55) - 0.001));
    b.set_fp("11.5", g.at(0, 0, false));  // crown pole: on the hair
    // 11.6: the most posterior midline vertex.
    std::uint32_t occ = 0;
    double zmin = 1e9;
    for (int r = 1; r + 1 < static_cast<int>(g.theta.size()); ++r) {
        if (!g.active(r, 0)) {
            continue;
        }
        const std::uint32_t v = g.at(r, 0, false);
        if (b.pos(v).y > -0.02 && b.pos(v).z < zmin) {
            zmin = b.pos(v).z;
            occ = v;
        }
    }
    b.set_fp("11.6", occ);
    (void)nc;

    // ---- Mouth bag, teeth, tongue. ----
    build_mouth_bag(b, g);
    const P3 lip_contact = b.pos(g.at(mr, mc, false));
    const double z_teeth = lip_contact.z - 0.0075;
    build_teeth(b, true, z_teeth, kMouthY - 0.0012, 0.0105);
    build_teeth(b, false, z_teeth - 0.0018, kMouthY - 0.0012, 0.0095);
    build_tongue(b, {0.0, kMouthY - 0.0068, z_teeth - 0.0065});  // tip below the lower incisal edge

    // ---- Eyeballs: sclera, iris and pupil as separate bands; iris radius = lid opening / 2. ----
    for (std::size_t e = 0; e < 2; ++e) {
        const bool left = e == 0;
        const P3 c = eyes.centre[e];
        const double irisd =
                b.pos(static_cast<std::uint32_t>(b.mesh.vertex_of(fap::fp(left ? "3.1" : "3.2"))))
                        .y -
                b.pos(static_cast<std::uint32_t>(b.mesh.vertex_of(fap::fp(left ? "3.3" : "3.4"))))
                        .y;
        const double a_iris = std::asin(std::clamp(0.5 * irisd / kEyeRadius, 0.05, 0.9));
        const double a_pupil = std::asin(std::clamp(irisd / 6.0 / kEyeRadius, 0.01, 0.5));
        const std::size_t first = b.mesh.parts.size();
        add_band(b, c, kEyeRadius, 0.0, a_pupil, 1, 20, left ? Part::LeftPupil : Part::RightPupil);
        b.set_fp(left ? "3.5" : "3.6", static_cast<std::uint32_t>(first));
        add_band(b, c, kEyeRadius, a_pupil, a_iris, 2, 20, left ? Part::LeftIris : Part::RightIris);
        add_band(b, c, kEyeRadius, a_iris, kPi * 0.62, 6, 20,
                 left ? Part::LeftEyeWhite : Part::RightEyeWhite);
        build_eye_socket(b, c);
    }
    build_ear(b, true);
    build_ear(b, false);
    build_shoulders(b);
    // Inner points: the centre of head rotation and the skull top under the hair.
    b.set_fp("7.1", b.add(kSpineTop, Part::Skin));
    const P3 crown = b.pos(g.at(0, 0, false));
    b.set_fp("11.4", b.add(crown - P3{0, kHairThickness, 0}, Part::Skin));

    b.mesh.detail.resize(2 * b.mesh.parts.size(), -1.0f);  // no hair or brow off the skin grid
    b.mesh.normals.assign(b.mesh.positions.size(), 0.0f);
    compute_normals(b.mesh.positions, b.mesh.indices, b.mesh.normals);
    return b.mesh;
}

}  // namespace

FaceMesh make_default_head() {
    static const FaceMesh kHead = build_head();
    return kHead;
}

}  // namespace player
