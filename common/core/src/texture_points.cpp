// SPDX-License-Identifier: MIT
// Reads and writes the texture-points JSON (photo-pixel positions of MPEG-4 feature points).
#include "fap/texture_points.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/read_file.hpp"

namespace fap {
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& what) {
    throw InputError(source + ": " + what);
}

int positive_int(const nlohmann::json& doc, const char* key, const std::string& source) {
    const auto it = doc.find(key);
    if (it == doc.end() || !it->is_number_integer() || it->get<long long>() <= 0 ||
        it->get<long long>() > 1'000'000) {
        fail(source, std::string("expected \"") + key +
                             "\" as a positive integer (photo size in pixels), found " +
                             (it == doc.end() ? std::string("nothing") : it->dump()));
    }
    return it->get<int>();
}

}  // namespace

TexturePoints parse_texture_points(std::string_view json_text, const std::string& source) {
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(json_text);
    } catch (const nlohmann::json::exception& e) {
        // parse_error, and out_of_range for a number beyond a double (1e999)
        fail(source, std::string("not valid JSON: ") + e.what());
    }
    if (!doc.is_object()) {
        fail(source, "expected a JSON object {\"width\", \"height\", \"points\"}");
    }
    TexturePoints out;
    if (const auto it = doc.find("image"); it != doc.end()) {
        if (!it->is_string()) {
            fail(source, "expected \"image\" as a string, found " + it->dump());
        }
        out.image = it->get<std::string>();
    }
    out.width = positive_int(doc, "width", source);
    out.height = positive_int(doc, "height", source);
    const auto pts = doc.find("points");
    if (pts == doc.end() || !pts->is_object()) {
        fail(source, "expected \"points\" as an object {\"3.5\": [x, y], ...}");
    }
    for (const auto& [key, value] : pts->items()) {
        const auto id = parse_feature_point(key);
        if (!id) {
            fail(source, "points: \"" + key + "\" is not an MPEG-4 feature point id (2.1 .. 11.6)");
        }
        if (!value.is_array() || value.size() != 2 || !value[0].is_number() ||
            !value[1].is_number()) {
            fail(source, "points." + key + ": expected [x, y] in pixels, found " + value.dump());
        }
        const double x = value[0].get<double>();
        const double y = value[1].get<double>();
        if (!std::isfinite(x) || !std::isfinite(y) || x < 0 || y < 0 || x > out.width ||
            y > out.height) {
            fail(source, "points." + key + ": [" + std::to_string(x) + ", " + std::to_string(y) +
                                 "] lies outside the " + std::to_string(out.width) + "x" +
                                 std::to_string(out.height) + " photo");
        }
        out.points.set(*id, Vec3{x, y, 0.0});
    }
    return out;
}

TexturePoints read_texture_points(const std::filesystem::path& path) {
    return parse_texture_points(read_file(path, "texture points"), path.string());
}

std::string format_texture_points(const TexturePoints& points) {
    nlohmann::ordered_json doc;
    doc["image"] = points.image;
    doc["width"] = points.width;
    doc["height"] = points.height;
    nlohmann::ordered_json pts = nlohmann::ordered_json::object();
    for (const auto& info : feature_points()) {
        if (const auto p = points.points.get(info.id)) {
            pts[info.id.str()] = {p->x, p->y};
        }
    }
    doc["points"] = pts;
    return doc.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void write_texture_points(const std::filesystem::path& path, const TexturePoints& points) {
    write_file_atomically(path, format_texture_points(points));
}

}  // namespace fap
