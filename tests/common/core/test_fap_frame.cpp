// SPDX-License-Identifier: MIT
// FapFrame accessors and range checks.
#include <gtest/gtest.h>

#include "fap/fap_frame.hpp"

namespace {

TEST(FapFrame, set_masks_and_clear_unmasks) {
    fap::FapFrame f;
    EXPECT_EQ(f.count(), 0);
    f.set(3, 120);
    EXPECT_TRUE(f.has(3));
    EXPECT_EQ(f.value(3), 120);
    EXPECT_EQ(f.count(), 1);
    f.clear(3);
    EXPECT_FALSE(f.has(3));
    EXPECT_EQ(f.value(3), 0);
    EXPECT_THROW(f.set(1, 3), std::logic_error);  // FAP 1 is structured
    EXPECT_THROW((void)f.has(69), std::logic_error);
    f.set_viseme({4, 2, 63, false});
    EXPECT_TRUE(f.has(1));
    f.clear(1);
    EXPECT_EQ(f.viseme, fap::Viseme{});
}

TEST(FapFrame, range_violations_name_the_fap_and_the_limit) {
    fap::FapFrame f;
    f.set(3, 500);
    f.set(19, 1024);
    EXPECT_TRUE(fap::range_violations(f).empty());
    f.set(3, -10);                    // open_jaw is unidirectional
    f.set(31, 2 * 900 + 1);           // beyond i_range * QP
    f.set_viseme({15, 0, 0, false});  // no viseme 15
    const auto v = fap::range_violations(f);
    ASSERT_EQ(v.size(), 3u);
    EXPECT_NE(v[0].find("viseme_select1"), std::string::npos) << v[0];
    EXPECT_NE(v[1].find("open_jaw"), std::string::npos) << v[1];
    EXPECT_NE(v[2].find("raise_l_i_eyebrow"), std::string::npos) << v[2];
    EXPECT_NE(v[2].find("1801"), std::string::npos) << v[2];
}

// What a receiver does with a flood of out-of-range values.
TEST(FapFrame, clamp_to_table_brings_every_field_into_range_and_counts_them) {
    fap::FapFrame f;
    f.set(3, 32767);    // open_jaw, unidirectional
    f.set(19, -32768);  // close_t_l_eyelid
    f.set(48, 100);     // in range: untouched
    fap::Viseme v;
    v.select1 = 200;
    v.blend = 99;
    f.set_viseme(v);
    ASSERT_FALSE(fap::range_violations(f).empty());
    EXPECT_EQ(fap::clamp_to_table(f), 4);
    EXPECT_TRUE(fap::range_violations(f).empty());
    EXPECT_EQ(f.value(3), fap::fap_info(3).max_abs_value());
    EXPECT_EQ(f.value(19), fap::fap_info(19).min_value());
    EXPECT_EQ(f.value(48), 100);
    EXPECT_EQ(fap::clamp_to_table(f), 0);
    fap::FapFrame neg;
    neg.set(3, -5);
    EXPECT_EQ(fap::clamp_to_table(neg), 1);
    EXPECT_EQ(neg.value(3), 0);
}

}  // namespace
