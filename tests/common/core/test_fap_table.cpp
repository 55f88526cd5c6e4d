// SPDX-License-Identifier: MIT
// The FAP table against the reference (mpeg4-fba.md §3, §5): spot checks of every column.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "fap/fap_table.hpp"

namespace {

using fap::FapuKind;
using fap::Vec3;

TEST(FapTable, has_68_rows_numbered_in_order) {
    const auto table = fap::fap_table();
    ASSERT_EQ(table.size(), 68u);
    std::set<std::string_view> names;
    for (std::size_t i = 0; i < table.size(); ++i) {
        EXPECT_EQ(table[i].number, static_cast<int>(i) + 1);
        EXPECT_TRUE(names.insert(table[i].name).second) << "duplicate name " << table[i].name;
    }
}

TEST(FapTable, lookup_by_number_and_name_agree) {
    for (const auto& f : fap::fap_table()) {
        auto n = fap::fap_number(f.name);
        ASSERT_TRUE(n.has_value()) << f.name;
        EXPECT_EQ(*n, f.number);
        EXPECT_EQ(&fap::fap_info(f.number), &f);
    }
    EXPECT_FALSE(fap::fap_number("open_mouth").has_value());
    EXPECT_THROW((void)fap::fap_info(0), std::out_of_range);
    EXPECT_THROW((void)fap::fap_info(69), std::out_of_range);
}

TEST(FapTable, spot_checks_units_directions_and_steps) {
    const auto& jaw = fap::fap_info(3);
    EXPECT_EQ(jaw.name, "open_jaw");
    EXPECT_EQ(jaw.unit, FapuKind::MNS);
    EXPECT_FALSE(jaw.bidirectional);
    EXPECT_EQ(jaw.direction, (Vec3{0, -1, 0}));
    EXPECT_EQ(jaw.feature_point, "2.1");
    EXPECT_EQ(jaw.quant_step, 4);
    EXPECT_EQ(jaw.min_value(), 0);

    EXPECT_EQ(fap::fap_info(6).unit, FapuKind::MW);           // stretch_l_cornerlip
    EXPECT_EQ(fap::fap_info(6).direction, (Vec3{1, 0, 0}));   // +x = the face's left
    EXPECT_EQ(fap::fap_info(7).direction, (Vec3{-1, 0, 0}));  // stretch_r outward = -x
    EXPECT_EQ(fap::fap_info(15).unit, FapuKind::MW);          // shift_jaw is MW, not MNS
    EXPECT_EQ(fap::fap_info(19).unit, FapuKind::IRISD);       // close_t_l_eyelid
    EXPECT_EQ(fap::fap_info(19).direction, (Vec3{0, -1, 0}));
    EXPECT_EQ(fap::fap_info(21).direction, (Vec3{0, 1, 0}));  // bottom lid closes upward
    EXPECT_EQ(fap::fap_info(23).unit, FapuKind::AU);
    EXPECT_EQ(fap::fap_info(23).quant_step, 128);
    EXPECT_EQ(fap::fap_info(31).unit, FapuKind::ENS);
    EXPECT_EQ(fap::fap_info(37).direction, (Vec3{-1, 0, 0}));  // squeeze_l toward the centre
    EXPECT_EQ(fap::fap_info(38).direction, (Vec3{1, 0, 0}));
    EXPECT_EQ(fap::fap_info(47).quant_step, 512);
    EXPECT_EQ(fap::fap_info(48).quant_step, 170);
    EXPECT_EQ(fap::fap_info(48).max_abs_value(), 1860 * 170);  // about pi rad
    EXPECT_EQ(fap::fap_info(52).i_range, 1860);
    EXPECT_EQ(fap::fap_info(52).feature_point, "8.2");
    EXPECT_EQ(fap::fap_info(68).name, "pull_r_ear");
    EXPECT_EQ(fap::fap_info(1).motion, fap::FapMotion::HighLevel);
    EXPECT_EQ(fap::fap_info(29).motion, fap::FapMotion::Dilation);
}

TEST(FapTable, groups_match_the_bitstream_mask_groups) {
    const std::pair<int, int> expected[] = {{1, 2},   {3, 18},  {19, 30}, {31, 38}, {39, 42},
                                            {43, 47}, {48, 50}, {51, 60}, {61, 64}, {65, 68}};
    for (int g = 1; g <= 10; ++g) {
        EXPECT_EQ(fap::fap_group_range(g), expected[g - 1]) << "group " << g;
        for (int n = expected[g - 1].first; n <= expected[g - 1].second; ++n) {
            EXPECT_EQ(fap::fap_info(n).group, g) << "FAP " << n;
        }
    }
    EXPECT_THROW((void)fap::fap_group_range(11), std::out_of_range);
}

TEST(FapTable, directions_are_unit_vectors_except_dilation_and_high_level) {
    for (const auto& f : fap::fap_table()) {
        const double len = std::sqrt(f.direction.x * f.direction.x + f.direction.y * f.direction.y +
                                     f.direction.z * f.direction.z);
        const bool no_direction =
                f.motion == fap::FapMotion::HighLevel || f.motion == fap::FapMotion::Dilation;
        EXPECT_NEAR(len, no_direction ? 0.0 : 1.0, 1e-12) << f.name;
        EXPECT_GT(f.quant_step, 0) << f.name;
        EXPECT_GT(f.i_range, 0) << f.name;
        EXPECT_GT(f.p_range, 0) << f.name;
    }
}

TEST(FapTable, left_right_pairs_mirror_each_other) {
    // Each _l_/_r_ pair differs only by the sign of x in its direction.
    for (const auto& f : fap::fap_table()) {
        std::string name(f.name);
        const auto pos = name.find("_l_");
        if (pos == std::string::npos || f.motion != fap::FapMotion::Translation) {
            continue;
        }
        name.replace(pos, 3, "_r_");
        auto twin = fap::fap_number(name);
        ASSERT_TRUE(twin.has_value()) << name;
        const auto& r = fap::fap_info(*twin);
        EXPECT_EQ(r.direction.x, -f.direction.x) << f.name;
        EXPECT_EQ(r.direction.y, f.direction.y) << f.name;
        EXPECT_EQ(r.unit, f.unit) << f.name;
        EXPECT_EQ(r.quant_step, f.quant_step) << f.name;
    }
}

TEST(FapTable, visemes_and_expressions) {
    EXPECT_EQ(fap::viseme_name(1), "PP");
    EXPECT_EQ(fap::viseme_name(14), "ou");
    EXPECT_EQ(fap::expression_name(1), "joy");
    EXPECT_EQ(fap::expression_name(6), "surprise");
    EXPECT_THROW((void)fap::viseme_name(15), std::out_of_range);
    EXPECT_THROW((void)fap::expression_name(-1), std::out_of_range);
}

}  // namespace
