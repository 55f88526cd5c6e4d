// SPDX-License-Identifier: MIT
// FAP units from a neutral face, and the conversion of displacements to FAP values and back.
#pragma once

#include "fap/fap_table.hpp"
#include "fap/feature_points.hpp"

namespace fap {

/// The neutral-face distances IRISD0, ES0, ENS0, MNS0, MW0 (model or pixel units). One FAPU is
/// the distance / 1024; AU is 1e-5 rad and needs no face.
struct Fapu {
    double irisd0 = 0;  ///< |3.1.y - 3.3.y|, upper to lower eyelid = iris diameter
    double es0 = 0;     ///< |3.5.x - 3.6.x|, pupil separation
    double ens0 = 0;    ///< |mean(3.5.y, 3.6.y) - 9.15.y|, eyes to nose base
    double mns0 = 0;    ///< |9.15.y - 2.2.y|, nose base to inner upper lip
    double mw0 = 0;     ///< |8.3.x - 8.4.x|, outer lip corners

    /// Distances from neutral feature points (3.1, 3.3, 3.5, 3.6, 9.15, 2.2, 8.3, 8.4).
    /// Throws InputError naming the missing point or the degenerate (zero/non-finite) distance.
    [[nodiscard]] static Fapu from_neutral(const FeaturePointSet& neutral);
    /// Validated construction from the five distances; throws InputError if any is <= 0 or not
    /// finite.
    [[nodiscard]] static Fapu from_distances(double irisd0, double es0, double ens0, double mns0,
                                             double mw0);

    /// The neutral distance X0 behind a translational unit; throws std::invalid_argument for
    /// AU/None.
    [[nodiscard]] double distance(FapuKind unit) const;
};

/// The neutral face fapcast's player draws by default (its built-in MPEG-4 head; metres, face
/// axes): the eight feature points behind the five FAPU. A FAP source with no face of its own (a
/// .fap replay) describes its stream with them; test_player_model checks that the head matches.
[[nodiscard]] const FeaturePointSet& reference_neutral_points();

/// FAP value of a displacement `d` (same length units as the Fapu) or, for AU, of an angle in
/// radians: round(d / X0 * 1024), or round(rad * 1e5). Throws std::invalid_argument for None.
[[nodiscard]] int to_fap_value(double d, FapuKind unit, const Fapu& fapu);
/// Inverse of to_fap_value: the displacement (or angle in radians) that `value` stands for.
[[nodiscard]] double to_displacement(double value, FapuKind unit, const Fapu& fapu);

}  // namespace fap
