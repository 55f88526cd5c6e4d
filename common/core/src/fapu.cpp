// SPDX-License-Identifier: MIT
// FAPU from neutral feature points, and displacement <-> FAP value conversion.
#include "fap/fapu.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "fap/error.hpp"

namespace fap {
namespace {

constexpr double kAuPerRadian = 1e5;

void require_distance(const char* name, double value, const char* points) {
    if (!std::isfinite(value) || value <= 1e-12) {
        std::ostringstream os;
        os << "degenerate neutral face: " << name << " (" << points
           << ") must be a positive distance, got " << value;
        throw InputError(os.str());
    }
}

}  // namespace

Fapu Fapu::from_distances(double irisd0, double es0, double ens0, double mns0, double mw0) {
    require_distance("IRISD0", irisd0, "3.1-3.3");
    require_distance("ES0", es0, "3.5-3.6");
    require_distance("ENS0", ens0, "3.5/3.6-9.15");
    require_distance("MNS0", mns0, "9.15-2.2");
    require_distance("MW0", mw0, "8.3-8.4");
    return Fapu{irisd0, es0, ens0, mns0, mw0};
}

Fapu Fapu::from_neutral(const FeaturePointSet& neutral) {
    const Vec3 lid_top = neutral.at(fp("3.1"));
    const Vec3 lid_bottom = neutral.at(fp("3.3"));
    const Vec3 pupil_l = neutral.at(fp("3.5"));
    const Vec3 pupil_r = neutral.at(fp("3.6"));
    const Vec3 nose = neutral.at(fp("9.15"));
    const Vec3 lip = neutral.at(fp("2.2"));
    const Vec3 corner_l = neutral.at(fp("8.3"));
    const Vec3 corner_r = neutral.at(fp("8.4"));
    return from_distances(std::abs(lid_top.y - lid_bottom.y), std::abs(pupil_l.x - pupil_r.x),
                          std::abs(0.5 * (pupil_l.y + pupil_r.y) - nose.y),
                          std::abs(nose.y - lip.y), std::abs(corner_l.x - corner_r.x));
}

double Fapu::distance(FapuKind unit) const {
    switch (unit) {
        case FapuKind::IRISD:
            return irisd0;
        case FapuKind::ES:
            return es0;
        case FapuKind::ENS:
            return ens0;
        case FapuKind::MNS:
            return mns0;
        case FapuKind::MW:
            return mw0;
        case FapuKind::AU:
        case FapuKind::None:
            break;
    }
    throw std::invalid_argument("FAPU " + std::string(to_string(unit)) +
                                " has no neutral-face distance");
}

int to_fap_value(double d, FapuKind unit, const Fapu& fapu) {
    if (unit == FapuKind::AU) {
        return static_cast<int>(std::lround(d * kAuPerRadian));
    }
    return static_cast<int>(std::lround(d / fapu.distance(unit) * 1024.0));
}

double to_displacement(double value, FapuKind unit, const Fapu& fapu) {
    if (unit == FapuKind::AU) {
        return value / kAuPerRadian;
    }
    return value * fapu.distance(unit) / 1024.0;
}

const FeaturePointSet& reference_neutral_points() {
    static const FeaturePointSet points = [] {
        // player::make_default_head()'s feature points (printed from the head; floats, so to ~1e-9
        // m).
        FeaturePointSet s;
        s.set(fp("3.1"), {0.0321914144, 0.0361418799, 0.0786274523});
        s.set(fp("3.3"), {0.0321914144, 0.0240064561, 0.0787029117});
        s.set(fp("3.5"), {0.0315000005, 0.0299999993, 0.0792379901});
        s.set(fp("3.6"), {-0.0315000005, 0.0299999993, 0.0792379901});
        s.set(fp("9.15"), {0.0, -0.0160323810, 0.0960085914});
        s.set(fp("2.2"), {0.0, -0.0379999988, 0.102017701});
        s.set(fp("8.3"), {0.0277245678, -0.0366740003, 0.0860547647});
        s.set(fp("8.4"), {-0.0277245678, -0.0366740003, 0.0860547647});
        return s;
    }();
    return points;
}

}  // namespace fap
