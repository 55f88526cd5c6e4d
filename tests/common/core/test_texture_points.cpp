// SPDX-License-Identifier: MIT
// The texture-points JSON (the tracker/player contract): parsing, errors and the round trip.
#include <gtest/gtest.h>

#include <string>

#include "fap/error.hpp"
#include "fap/texture_points.hpp"

namespace {

constexpr const char* kPoints = R"({"image": "p.png", "width": 200, "height": 100,
  "points": {"3.5": [120, 40], "3.6": [80, 40], "8.3": [115, 75], "8.4": [85, 75],
             "9.3": [100, 58], "2.1": [100, 95], "4.1": [110, 28], "4.2": [90, 28]}})";

TEST(TexturePoints, parses_the_schema_and_round_trips) {
    const auto tp = fap::parse_texture_points(kPoints, "t.json");
    EXPECT_EQ(tp.image, "p.png");
    EXPECT_EQ(tp.width, 200);
    EXPECT_EQ(tp.height, 100);
    EXPECT_EQ(tp.points.count(), 8);
    EXPECT_DOUBLE_EQ(tp.points.at(fap::fp("3.5")).x, 120.0);
    const auto again = fap::parse_texture_points(fap::format_texture_points(tp), "round-trip");
    EXPECT_EQ(again.points.count(), 8);
    EXPECT_DOUBLE_EQ(again.points.at(fap::fp("8.4")).y, 75.0);
}

TEST(TexturePoints, rejects_bad_documents_with_the_source_and_key) {
    auto message = [](const std::string& text) {
        try {
            (void)fap::parse_texture_points(text, "pts.json");
        } catch (const fap::InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message("{").find("pts.json"), std::string::npos);
    EXPECT_NE(message(R"({"width": 10, "points": {}})").find("height"), std::string::npos);
    EXPECT_NE(message(R"({"width": 10, "height": 10, "points": {"3.99": [1, 1]}})").find("3.99"),
              std::string::npos);
    EXPECT_NE(message(R"({"width": 10, "height": 10, "points": {"3.5": [1]}})").find("3.5"),
              std::string::npos);
    EXPECT_NE(message(R"({"width": 10, "height": 10, "points": {"3.5": [11, 1]}})").find("outside"),
              std::string::npos);
    // Found by fuzz_texture_points: nlohmann's out_of_range (not a parse_error) escaped.
    EXPECT_NE(message(R"({"width": 1e999})").find("pts.json: not valid JSON"), std::string::npos);
}

}  // namespace
