// SPDX-License-Identifier: MIT
// player_asset: glTF round trips, hostile files, and a loaded face animated like the default head.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>

#include "face_fixture.hpp"
#include "fap/error.hpp"
#include "fap/fap_file.hpp"
#include "fap/fapu.hpp"
#include "player/deformer.hpp"
#include "player/gltf_io.hpp"
#include "player/head_model.hpp"

namespace {
using namespace player_test;

TEST(Gltf, round_trip_keeps_everything) {
    FaceMesh m = head();
    player::MorphTarget t;
    t.name = "fap:open_jaw@512";
    t.deltas.assign(m.positions.size(), 0.0f);
    t.deltas[3 * static_cast<std::size_t>(m.vertex_of(fap::fp("2.1"))) + 1] = -0.01f;
    m.morph_targets.push_back(t);
    m.morph_targets.push_back({"smile", std::vector<float>(m.positions.size(), 0.001f)});
    for (const char* ext : {".glb", ".gltf"}) {
        const auto path = temp_path(std::string("head") + ext);
        player::write_gltf(m, path);
        const FaceMesh r = player::load_gltf(path);
        std::filesystem::remove(path);
        EXPECT_EQ(r.positions, m.positions) << ext;
        EXPECT_EQ(r.normals, m.normals) << ext;
        EXPECT_EQ(r.indices, m.indices) << ext;
        EXPECT_EQ(r.parts, m.parts) << ext;
        EXPECT_EQ(r.detail, m.detail) << ext;
        EXPECT_EQ(r.feature_vertex, m.feature_vertex) << ext;
        ASSERT_EQ(r.morph_targets.size(), 2u) << ext;
        EXPECT_EQ(r.morph_targets[0].name, "fap:open_jaw@512");
        EXPECT_EQ(r.morph_targets[0].deltas, m.morph_targets[0].deltas);
        EXPECT_EQ(r.morph_targets[1].name, "smile");
        EXPECT_EQ(r.morph_targets[1].deltas, m.morph_targets[1].deltas);
    }
}

// The from-bytes reader (fuzzing, tests) reads what the writer writes, as load_gltf does, and
// never a file: a buffer outside the bytes is an error naming the source.
TEST(Gltf, bytes_read_like_the_file_and_name_no_other_file) {
    const FaceMesh m = head();
    for (const bool binary : {true, false}) {
        const auto path = temp_path(binary ? "bytes.glb" : "bytes.gltf");
        player::write_gltf(m, path);
        const FaceMesh from_file = player::load_gltf(path);
        std::ifstream in(path, std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), {});
        EXPECT_EQ(bytes, player::format_gltf(m, binary));
        const FaceMesh r = player::parse_gltf(bytes, "memory");
        EXPECT_EQ(r.positions, from_file.positions) << binary;
        EXPECT_EQ(r.indices, from_file.indices) << binary;
        EXPECT_EQ(r.parts, from_file.parts) << binary;
        EXPECT_EQ(r.feature_vertex, from_file.feature_vertex) << binary;
        std::filesystem::remove(path);
    }
    // A .gltf whose buffer is a file that exists and holds the right bytes.
    const auto bin = temp_path("outside.bin");
    {
        const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
        std::ofstream(bin, std::ios::binary).write(reinterpret_cast<const char*>(xyz), sizeof xyz);
    }
    const std::string json =
            R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":")" + bin.string() +
            R"("}],"bufferViews":[{"buffer":0,"byteLength":36}],"accessors":[{"bufferView":0,)"
            R"("componentType":5126,"count":3,"type":"VEC3"}],"meshes":[{"primitives":[{)"
            R"("attributes":{"POSITION":0}}],"extras":{"mpeg4_feature_points":{"3.5":0}}}]})";
    try {
        (void)player::parse_gltf(json, "memory");
        ADD_FAILURE() << "a buffer outside the bytes was read";
    } catch (const fap::InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("glTF 'memory'"), std::string::npos) << msg;
        EXPECT_NE(msg.find("external files are not read"), std::string::npos) << msg;
    }
    std::filesystem::remove(bin);
}

TEST(Gltf, a_fap_named_morph_target_is_driven_by_its_fap) {
    FaceMesh m = head();
    const auto chin = static_cast<std::size_t>(m.vertex_of(fap::fp("2.1")));
    player::MorphTarget t{"fap:open_jaw@512", std::vector<float>(m.positions.size(), 0.0f)};
    t.deltas[chin * 3 + 1] = -0.01f;
    m.morph_targets.push_back(t);
    m.morph_targets.push_back({"free", std::vector<float>(m.positions.size(), 0.0f)});
    m.morph_targets[1].deltas[chin * 3] = 0.002f;
    Deformer d(m);
    EXPECT_EQ(d.morph_fap(0), 3);
    EXPECT_EQ(d.morph_fap(1), 0);
    std::vector<float> pos(m.positions.size()), nrm(pos.size());
    d.apply(frame_with({{3, 256}}), pos, nrm);  // half the target's value
    EXPECT_NEAR(pos[chin * 3 + 1], m.positions[chin * 3 + 1] - 0.005f, 1e-6);
    d.set_morph_weight(1, 0.5f);
    d.apply(fap::FapFrame{}, pos, nrm);
    EXPECT_NEAR(pos[chin * 3], m.positions[chin * 3] + 0.001f, 1e-6);
}

// The InputError message of loading `path` ("no error" when it loads).
std::string gltf_load_error(const std::filesystem::path& path) {
    try {
        (void)player::load_gltf(path);
    } catch (const fap::InputError& e) {
        return e.what();
    }
    return "no error";
}

// An accessor count of 2e9 is an error naming the file, not std::bad_alloc.
TEST(Gltf, a_huge_accessor_count_is_an_input_error_not_an_allocation) {
    const auto path = temp_path("huge.gltf");
    player::write_gltf(player::make_default_head(), path);
    std::string text;
    {
        std::ifstream in(path);
        text.assign(std::istreambuf_iterator<char>(in), {});
    }
    // Every accessor claims 2e9 elements (the buffers stay as they are).
    for (std::size_t at = text.find("\"count\": "); at != std::string::npos;
         at = text.find("\"count\": ", at + 1)) {
        const std::size_t end = text.find_first_not_of("0123456789", at + 9);
        text.replace(at + 9, end - (at + 9), "2000000000");
    }
    std::ofstream(path) << text;
    const std::string msg = gltf_load_error(path);
    EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("2000000000 vertices in all"), std::string::npos) << msg;
    std::filesystem::remove(path);
}

// A 400-byte file whose four primitives share one accessor of 16M vertices without a buffer (read
// as zeros) made the player allocate 2.3 GB and take 73 s: the totals of a face are bounded from
// the accessors' counts, before anything is read.
TEST(Gltf, a_tiny_file_cannot_claim_millions_of_vertices) {
    const std::string map =
            R"("extras":{"mpeg4_feature_points":{"3.1":0,"3.3":0,"3.5":0,"3.6":1,"9.15":2,)"
            R"("2.2":3,"8.3":4,"8.4":5}})";
    const std::string zeros =
            R"({"asset":{"version":"2.0"},"accessors":[{"componentType":5126,"count":16777215,)"
            R"("type":"VEC3"}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}},)"
            R"({"attributes":{"POSITION":0}},{"attributes":{"POSITION":0}},)"
            R"({"attributes":{"POSITION":0}}],)" +
            map + "}]}";
    const auto t0 = std::chrono::steady_clock::now();
    try {
        (void)player::parse_gltf(zeros, "zeros.gltf");
        ADD_FAILURE() << "accepted 64M vertices";
    } catch (const fap::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("16777215 vertices in all, beyond the 1048576"),
                  std::string::npos)
                << e.what();
    }
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
}

// Found by fuzz_gltf: an attribute with fewer elements than POSITION was accepted (the renderer
// then read past its end), and a POSITION naming no accessor was read out of bounds.
TEST(Gltf, attributes_must_have_one_element_per_vertex_and_accessors_must_exist) {
    std::string json = player::format_gltf(head(), false);
    // The first accessor is POSITION's: one vertex fewer than NORMAL and the others have.
    const auto count = json.find("\"count\": ");
    ASSERT_NE(count, std::string::npos);
    const std::size_t end = json.find_first_not_of("0123456789", count + 9);
    const long n = std::stol(json.substr(count + 9, end - (count + 9)));
    json.replace(count + 9, end - (count + 9), std::to_string(n - 1));
    try {
        (void)player::parse_gltf(json, "short.gltf");
        ADD_FAILURE() << "a mesh with one vertex fewer than its normals was accepted";
    } catch (const fap::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("NORMAL: " + std::to_string(n) +
                                             " elements, expected one per vertex"),
                  std::string::npos)
                << e.what();
    }
    const std::string first = "\"POSITION\": 0";
    const auto position = json.find(first);
    ASSERT_NE(position, std::string::npos);
    json.replace(position, first.size(), "\"POSITION\": 99");
    try {
        (void)player::parse_gltf(json, "missing.gltf");
        ADD_FAILURE() << "POSITION naming no accessor was accepted";
    } catch (const fap::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("accessor 99 does not exist"), std::string::npos)
                << e.what();
    }
}

TEST(Gltf, a_file_without_the_feature_point_map_is_rejected_by_name) {
    FaceMesh m;
    m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    m.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
    m.indices = {0, 1, 2};
    m.parts.assign(3, Part::Skin);
    m.feature_vertex.fill(-1);
    const auto path = temp_path("nomap.glb");
    player::write_gltf(m, path);  // writes an empty map, then we strip it below
    // A map with only two points: the FAPU points are missing.
    m.feature_vertex[static_cast<std::size_t>(*fap::feature_point_index(fap::fp("3.5")))] = 0;
    m.feature_vertex[static_cast<std::size_t>(*fap::feature_point_index(fap::fp("3.6")))] = 1;
    player::write_gltf(m, path);
    try {
        (void)player::load_gltf(path);
        FAIL() << "expected an InputError";
    } catch (const fap::InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
        EXPECT_NE(msg.find("3.1"), std::string::npos) << msg;
        EXPECT_NE(msg.find("9.15"), std::string::npos) << msg;
    }
    std::filesystem::remove(path);
    // A glTF whose mesh has no extras at all.
    const auto plain = temp_path("plain.gltf");
    {
        std::ofstream out(plain);
        out << R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],)"
            << R"("bufferViews":[{"buffer":0,"byteLength":36}],"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],)"
            << R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
    }
    const std::string msg = gltf_load_error(plain);
    EXPECT_NE(msg.find(plain.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("mpeg4_feature_points"), std::string::npos) << msg;
    std::filesystem::remove(plain);
    EXPECT_THROW((void)player::load_gltf(temp_path("does_not_exist.glb")), fap::InputError);
}

TEST(Gltf, a_loaded_face_animates_like_the_default_head) {
    const auto path = temp_path("anim.glb");
    player::write_gltf(head(), path);
    const FaceMesh r = player::load_gltf(path);
    std::filesystem::remove(path);
    Deformer d(r);
    const auto f = frame_with({{3, 300}, {19, 400}, {53, 100}});
    std::vector<float> a(r.positions.size()), b(a.size()), na(a.size()), nb(a.size());
    d.apply(f, a, na);
    deformer().apply(f, b, nb);
    for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_NEAR(a[i], b[i], 1e-6) << i;
    }
}

}  // namespace
