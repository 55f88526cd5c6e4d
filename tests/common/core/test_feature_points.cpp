// SPDX-License-Identifier: MIT
// The 84 FDP feature points: ids, parsing, dense indexing and FeaturePointSet.
#include <gtest/gtest.h>

#include "fap/error.hpp"
#include "fap/feature_points.hpp"

namespace {

TEST(FeaturePoints, there_are_84_with_the_standard_group_sizes) {
    const auto points = fap::feature_points();
    ASSERT_EQ(points.size(), 84u);
    int per_group[12] = {};
    for (const auto& p : points) {
        ++per_group[p.id.group];
        EXPECT_FALSE(p.description.empty());
    }
    const int expected[] = {14, 14, 6, 4, 4, 1, 10, 15, 10, 6};
    for (int g = 2; g <= 11; ++g) {
        EXPECT_EQ(per_group[g], expected[g - 2]) << "group " << g;
    }
}

TEST(FeaturePoints, parse_and_index_round_trip) {
    int i = 0;
    for (const auto& p : fap::feature_points()) {
        auto id = fap::parse_feature_point(p.id.str());
        ASSERT_TRUE(id.has_value()) << p.id.str();
        EXPECT_EQ(*id, p.id);
        EXPECT_EQ(fap::feature_point_index(p.id), i++);
    }
    EXPECT_EQ(fap::fp("3.5").str(), "3.5");
    EXPECT_EQ(fap::fp("11.6").group, 11);
}

TEST(FeaturePoints, rejects_ids_outside_the_standard) {
    for (const char* bad :
         {"", "3", "3.", ".5", "1.1", "2.15", "7.2", "12.1", "3.5x", "a.b", "3..5", "-2.1"}) {
        EXPECT_FALSE(fap::parse_feature_point(bad).has_value()) << bad;
    }
    EXPECT_THROW((void)fap::fp("2.0"), std::invalid_argument);
}

TEST(FeaturePointSet, stores_and_reports_missing_points) {
    fap::FeaturePointSet set;
    EXPECT_EQ(set.count(), 0);
    set.set(fap::fp("9.15"), {1, 2, 3});
    EXPECT_TRUE(set.has(fap::fp("9.15")));
    EXPECT_EQ(set.at(fap::fp("9.15")), (fap::Vec3{1, 2, 3}));
    EXPECT_EQ(set.count(), 1);
    try {
        (void)set.at(fap::fp("3.5"));
        FAIL() << "expected InputError";
    } catch (const fap::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("3.5"), std::string::npos) << e.what();
    }
    set.clear(fap::fp("9.15"));
    EXPECT_FALSE(set.get(fap::fp("9.15")).has_value());
    EXPECT_THROW(set.set({2, 20}, {}), std::logic_error);
}

}  // namespace
