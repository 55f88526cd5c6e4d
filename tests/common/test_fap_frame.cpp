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

}  // namespace
