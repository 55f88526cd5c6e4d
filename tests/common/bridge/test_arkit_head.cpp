// SPDX-License-Identifier: MIT
// fap_arkit_head: the built-in head and a clone as glTF with ARKit's 52 morph targets, checked by
// the Khronos glTF validator (npm gltf-validator; scripts/fetch_gltf_validator.sh installs it,
// the test skips without it) and read back: the names, and targets that move the right part.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "fap/avatar/vmc_mapping.hpp"
#include "fap/feature_points.hpp"
#include "player/gltf_io.hpp"
#include "run_command.hpp"
#include "temp_folder.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kValidator = fs::path(FAP_NPM_CACHE) / "node_modules" / "gltf-validator";

nlohmann::json validate(const fs::path& file) {
    const auto r = fap::testing::run_command("node " FAP_VALIDATE_JS " " FAP_NPM_CACHE " " +
                                             file.string());
    EXPECT_EQ(r.status, 0) << r.output;
    return nlohmann::json::parse(r.output.substr(r.output.find('{')));
}

// The y displacement of feature point `id` in target `t`.
float dy(const player::FaceMesh& m, const player::MorphTarget& t, const char* id) {
    const auto v = m.vertex_of(*fap::parse_feature_point(id));
    EXPECT_GE(v, 0) << id;
    return t.deltas[static_cast<std::size_t>(v) * 3 + 1];
}

class ArkitHead : public ::testing::Test {
protected:
    void SetUp() override {
        if (!fs::exists(kValidator) ||
            fap::testing::run_command("command -v node >/dev/null").status != 0) {
            GTEST_SKIP() << "no node or " << kValidator << " (scripts/fetch_gltf_validator.sh)";
        }
    }
    fap::testing::TempFolder tmp_;
};

TEST_F(ArkitHead, the_built_in_head_validates_with_the_52_names_and_moves_the_right_parts) {
    const fs::path out = tmp_.path() / "head.glb";
    const auto r =
            fap::testing::run_command(std::string(FAP_ARKIT_HEAD_PATH) + " --out " + out.string());
    ASSERT_EQ(r.status, 0) << r.output;
    const auto report = validate(out);
    EXPECT_EQ(report["errors"], 0) << report.dump();
    EXPECT_EQ(report["warnings"], 0) << report.dump();
    const player::FaceMesh m = player::load_gltf(out);
    const auto names = fap::avatar::names(fap::avatar::NameSet::Arkit);
    ASSERT_EQ(m.morph_targets.size(), names.size());
    std::map<std::string, const player::MorphTarget*> t;
    for (std::size_t i = 0; i < names.size(); ++i) {
        EXPECT_EQ(m.morph_targets[i].name, names[i]);
        t[m.morph_targets[i].name] = &m.morph_targets[i];
    }
    EXPECT_LT(dy(m, *t["JawOpen"], "2.1"), -0.005f) << "the chin goes down";
    EXPECT_LT(dy(m, *t["EyeBlinkLeft"], "3.1"), -0.001f) << "the left upper lid goes down";
    EXPECT_EQ(dy(m, *t["EyeBlinkLeft"], "3.2"), 0.0f) << "the right one stays";
    EXPECT_GT(dy(m, *t["MouthSmileLeft"], "8.3"), 0.001f) << "the left corner goes up";
    EXPECT_EQ(dy(m, *t["MouthSmileLeft"], "8.4"), 0.0f);
    EXPECT_GT(dy(m, *t["BrowInnerUp"], "4.1"), 0.001f);
    // MouthClose is a corrective on JawOpen: it lifts the lower lip back up.
    EXPECT_GT(dy(m, *t["MouthClose"], "2.3"), 0.001f);
    for (const char* none : {"MouthDimpleLeft", "MouthDimpleRight"}) {
        for (const float d : t[none]->deltas) {
            ASSERT_EQ(d, 0.0f) << none << ": no FAP moves it";
        }
    }
}

TEST_F(ArkitHead, a_clone_validates_too) {
    const fs::path photo = fs::path(FAP_SHARED_DATA) / "faces" / "astronaut.png";
    if (!fs::exists(photo)) {
        GTEST_SKIP() << "no " << photo;
    }
    const fs::path out = tmp_.path() / "clone.gltf";
    const auto r = fap::testing::run_command(
            std::string(FAP_ARKIT_HEAD_PATH) + " --out " + out.string() + " --texture " +
            photo.string() + " --texture-points " FAP_TEST_DATA "/astronaut_points.json");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(r.output.find("libpng"), std::string::npos) << r.output;
    const auto report = validate(out);
    EXPECT_EQ(report["errors"], 0) << report.dump();
    EXPECT_EQ(player::load_gltf(out).morph_targets.size(), 52u);
}

TEST(ArkitHeadCli, bad_command_lines_exit_2) {
    for (const std::string args : {"", "--out head.obj", "--out h.glb --texture x.png"}) {
        const auto r = fap::testing::run_command(std::string(FAP_ARKIT_HEAD_PATH) + " " + args);
        EXPECT_EQ(r.status, 2) << args << ": " << r.output;
        EXPECT_EQ(r.output.rfind("fap_arkit_head: error: ", 0), 0u) << r.output;
    }
}

}  // namespace
