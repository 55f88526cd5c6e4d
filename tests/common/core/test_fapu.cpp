// SPDX-License-Identifier: MIT
// FAPU from neutral points, degenerate faces, and displacement <-> value conversion.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "fap/error.hpp"
#include "fap/fapu.hpp"

namespace {

using fap::fp;

fap::FeaturePointSet neutral_face() {
    fap::FeaturePointSet s;
    s.set(fp("3.5"), {30, 40, 0});  // left pupil (+x = the face's left)
    s.set(fp("3.6"), {-30, 40, 0});
    s.set(fp("3.1"), {30, 46, 0});  // upper lid, 12 above the lower lid
    s.set(fp("3.3"), {30, 34, 0});
    s.set(fp("9.15"), {0, 0, 10});
    s.set(fp("2.2"), {0, -20, 8});
    s.set(fp("8.3"), {25, -22, 6});
    s.set(fp("8.4"), {-25, -22, 6});
    return s;
}

TEST(Fapu, from_neutral_measures_the_standard_distances) {
    const auto u = fap::Fapu::from_neutral(neutral_face());
    EXPECT_DOUBLE_EQ(u.irisd0, 12);
    EXPECT_DOUBLE_EQ(u.es0, 60);
    EXPECT_DOUBLE_EQ(u.ens0, 40);
    EXPECT_DOUBLE_EQ(u.mns0, 20);
    EXPECT_DOUBLE_EQ(u.mw0, 50);
    EXPECT_DOUBLE_EQ(u.distance(fap::FapuKind::MW), 50);
    EXPECT_THROW((void)u.distance(fap::FapuKind::AU), std::invalid_argument);
}

TEST(Fapu, missing_point_is_named) {
    auto s = neutral_face();
    s.clear(fp("8.4"));
    try {
        (void)fap::Fapu::from_neutral(s);
        FAIL();
    } catch (const fap::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("8.4"), std::string::npos) << e.what();
    }
}

TEST(Fapu, degenerate_face_is_rejected_with_the_distance_named) {
    auto s = neutral_face();
    s.set(fp("3.6"), {30, 40, 0});  // both pupils at one place: ES0 = 0
    try {
        (void)fap::Fapu::from_neutral(s);
        FAIL();
    } catch (const fap::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("ES0"), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)fap::Fapu::from_distances(1, 1, 1, 1, -2), fap::InputError);
    EXPECT_THROW(
            (void)fap::Fapu::from_distances(std::numeric_limits<double>::quiet_NaN(), 1, 1, 1, 1),
            fap::InputError);
    EXPECT_THROW(
            (void)fap::Fapu::from_distances(1, 1, 1, std::numeric_limits<double>::infinity(), 1),
            fap::InputError);
}

TEST(Fapu, the_papers_example_mouth_edge_moves_102) {
    // Mouth width 100 dots, edge moved 10 dots: value = round(10 / 100 * 1024) = 102.
    const auto u = fap::Fapu::from_distances(10, 60, 40, 20, 100);
    EXPECT_EQ(fap::to_fap_value(10, fap::FapuKind::MW, u), 102);
    EXPECT_EQ(fap::to_fap_value(-10, fap::FapuKind::MW, u), -102);
    EXPECT_DOUBLE_EQ(fap::to_displacement(1024, fap::FapuKind::MW, u), 100);
}

TEST(Fapu, angles_are_in_units_of_1e_5_rad) {
    const auto u = fap::Fapu::from_distances(1, 1, 1, 1, 1);
    EXPECT_EQ(fap::to_fap_value(0.1, fap::FapuKind::AU, u), 10000);
    EXPECT_NEAR(fap::to_displacement(31416, fap::FapuKind::AU, u), 0.31416, 1e-12);
    EXPECT_THROW((void)fap::to_fap_value(1, fap::FapuKind::None, u), std::invalid_argument);
}

TEST(Fapu, conversion_round_trips_within_half_a_unit) {
    const auto u = fap::Fapu::from_neutral(neutral_face());
    for (auto unit : {fap::FapuKind::IRISD, fap::FapuKind::ES, fap::FapuKind::ENS,
                      fap::FapuKind::MNS, fap::FapuKind::MW}) {
        for (double d = -7.3; d < 7.3; d += 0.37) {
            const int v = fap::to_fap_value(d, unit, u);
            EXPECT_LE(std::abs(fap::to_displacement(v, unit, u) - d),
                      u.distance(unit) / 1024 / 2 + 1e-12);
        }
    }
}

}  // namespace
