// SPDX-License-Identifier: MIT
// Init boxes: mouth split, validation and the version-1 JSON schema (load/save).
#include "tracker/init_boxes.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/read_file.hpp"

namespace tracker {
namespace {

using nlohmann::json;

cv::Rect rect_from(const cv::Rect& outer, double x0, double y0, double x1, double y1) {
    const auto px = [&](double f) {
        return outer.x + static_cast<int>(std::lround(f * outer.width));
    };
    const auto py = [&](double f) {
        return outer.y + static_cast<int>(std::lround(f * outer.height));
    };
    return {px(x0), py(y0), std::max(1, px(x1) - px(x0)), std::max(1, py(y1) - py(y0))};
}

json to_json(const cv::Rect& r) { return json::array({r.x, r.y, r.width, r.height}); }

cv::Rect rect_at(const json& j, const std::string& key, const std::string& source) {
    const auto fail = [&](const std::string& what) -> cv::Rect {
        throw fap::InputError("init boxes '" + source + "': key '" + key + "' " + what +
                              " (expected [x, y, width, height] in pixels, width and height > 0)");
    };
    if (!j.is_array() || j.size() != 4) {
        return fail("is " + j.dump() + ", not an array of 4 integers");
    }
    int v[4] = {};
    for (std::size_t i = 0; i < 4; ++i) {
        if (!j[i].is_number_integer()) {
            return fail("has non-integer element " + j[i].dump());
        }
        const auto value = j[i].get<long long>();
        if (value < -100000 || value > 100000) {
            return fail("has out-of-range element " + std::to_string(value));
        }
        v[i] = static_cast<int>(value);
    }
    if (v[2] <= 0 || v[3] <= 0) {
        return fail("has a non-positive size " + std::to_string(v[2]) + "x" + std::to_string(v[3]));
    }
    return {v[0], v[1], v[2], v[3]};
}

cv::Rect required(const json& root, const char* key, const std::string& source) {
    if (!root.contains(key)) {
        throw fap::InputError("init boxes '" + source + "': missing key '" + key +
                              "' (expected [x, y, width, height])");
    }
    return rect_at(root.at(key), key, source);
}

}  // namespace

void split_mouth_box(InitBoxes& b) {
    if (b.mouth.empty()) {
        throw fap::InputError("init boxes: the mouth box is empty, cannot split it into regions");
    }
    b.above_lip = rect_from(b.mouth, 0.2, 0.0, 0.8, 0.25);
    b.upper_lip = rect_from(b.mouth, 0.2, 0.25, 0.8, 0.5);
    b.lower_lip = rect_from(b.mouth, 0.2, 0.5, 0.8, 0.75);
    b.jaw = rect_from(b.mouth, 0.2, 0.75, 0.8, 1.0);
    b.right_corner = rect_from(b.mouth, 0.0, 0.25, 0.2, 0.75);  // image left = subject's right
    b.left_corner = rect_from(b.mouth, 0.8, 0.25, 1.0, 0.75);
}

void validate_init_boxes(const InitBoxes& b, cv::Size frame_size) {
    const std::pair<const char*, const cv::Rect*> boxes[] = {{"left_pupil", &b.left_pupil},
                                                             {"right_pupil", &b.right_pupil},
                                                             {"left_brow", &b.left_brow},
                                                             {"right_brow", &b.right_brow},
                                                             {"nose", &b.nose},
                                                             {"mouth", &b.mouth},
                                                             {"above_lip", &b.above_lip},
                                                             {"upper_lip", &b.upper_lip},
                                                             {"lower_lip", &b.lower_lip},
                                                             {"jaw", &b.jaw},
                                                             {"left_corner", &b.left_corner},
                                                             {"right_corner", &b.right_corner}};
    const cv::Rect frame(0, 0, frame_size.width, frame_size.height);
    if (!frame.empty() && !b.frame_size.empty() && b.frame_size != frame_size) {
        std::ostringstream os;
        os << "init boxes: made for " << b.frame_size.width << "x" << b.frame_size.height
           << " frames (their frame_size), but the frame is " << frame_size.width << "x"
           << frame_size.height
           << "; expected boxes made on this video (tracker_node --auto-init "
              "--init-out, or boxes drawn on its first frame)";
        throw fap::InputError(os.str());
    }
    for (const auto& [name, r] : boxes) {
        if (r->width <= 0 || r->height <= 0) {
            throw fap::InputError(std::string("init boxes: '") + name + "' is empty (" +
                                  std::to_string(r->width) + "x" + std::to_string(r->height) +
                                  "), expected a positive size");
        }
        if (!frame.empty() &&
            (r->x < 0 || r->y < 0 || r->br().x > frame.width || r->br().y > frame.height)) {
            std::ostringstream os;
            os << "init boxes: '" << name << "' " << *r << " lies outside the " << frame.width
               << "x" << frame.height << " frame";
            throw fap::InputError(os.str());
        }
    }
    const auto cx = [](const cv::Rect& r) { return r.x + r.width / 2; };
    if (cx(b.left_pupil) <= cx(b.right_pupil)) {
        throw fap::InputError(
                "init boxes: left_pupil must be right of right_pupil in the image (left = the "
                "subject's left = image right for a non-mirrored camera); got left_pupil x=" +
                std::to_string(cx(b.left_pupil)) +
                ", right_pupil x=" + std::to_string(cx(b.right_pupil)));
    }
    if (cx(b.left_corner) <= cx(b.right_corner)) {
        throw fap::InputError("init boxes: left_corner must be right of right_corner in the image");
    }
    if (b.nose.y + b.nose.height / 2 <= b.left_pupil.y ||
        b.mouth.y + b.mouth.height / 2 <= b.nose.y + b.nose.height / 2) {
        throw fap::InputError("init boxes: expected pupils above the nose above the mouth");
    }
    const auto cy = [](const cv::Rect& r) { return r.y + r.height / 2; };
    if (cy(b.left_brow) >= cy(b.left_pupil) || cy(b.right_brow) >= cy(b.right_pupil)) {
        throw fap::InputError("init boxes: expected each brow above its pupil; got left_brow y=" +
                              std::to_string(cy(b.left_brow)) +
                              " vs left_pupil y=" + std::to_string(cy(b.left_pupil)) +
                              ", right_brow y=" + std::to_string(cy(b.right_brow)) +
                              " vs right_pupil y=" + std::to_string(cy(b.right_pupil)));
    }
}

InitBoxes parse_init_boxes(const std::string& text, const std::string& source) {
    json root;
    try {
        root = json::parse(text);
    } catch (const json::parse_error& e) {
        throw fap::InputError("init boxes '" + source + "': malformed JSON at byte " +
                              std::to_string(e.byte) + ": " + e.what());
    } catch (const json::exception& e) {  // out_of_range: a number beyond a double (1e999)
        throw fap::InputError("init boxes '" + source + "': malformed JSON: " + e.what());
    }
    if (!root.is_object()) {
        throw fap::InputError("init boxes '" + source + "': expected a JSON object, got " +
                              std::string(root.type_name()));
    }
    if (root.contains("version") &&
        (!root["version"].is_number_integer() || root["version"].get<int>() != 1)) {
        throw fap::InputError("init boxes '" + source + "': unsupported version " +
                              root["version"].dump() + " (expected 1)");
    }
    InitBoxes b;
    b.left_pupil = required(root, "left_pupil", source);
    b.right_pupil = required(root, "right_pupil", source);
    b.left_brow = required(root, "left_brow", source);
    b.right_brow = required(root, "right_brow", source);
    b.nose = required(root, "nose", source);
    b.mouth = required(root, "mouth", source);
    split_mouth_box(b);
    const std::pair<const char*, cv::Rect*> optional_boxes[] = {
            {"above_lip", &b.above_lip},     {"upper_lip", &b.upper_lip},
            {"lower_lip", &b.lower_lip},     {"jaw", &b.jaw},
            {"left_corner", &b.left_corner}, {"right_corner", &b.right_corner}};
    for (const auto& [key, r] : optional_boxes) {
        if (root.contains(key)) {
            *r = rect_at(root.at(key), key, source);
        }
    }
    if (root.contains("jaw_markers")) {
        const auto& m = root.at("jaw_markers");
        if (!m.is_array()) {
            throw fap::InputError("init boxes '" + source +
                                  "': key 'jaw_markers' must be an array of [x, y, w, h]");
        }
        for (const auto& r : m) {
            b.jaw_markers.push_back(rect_at(r, "jaw_markers", source));
        }
    }
    cv::Size frame_size;
    if (root.contains("frame_size")) {
        const auto& fs = root.at("frame_size");
        if (!fs.is_array() || fs.size() != 2 || !fs[0].is_number_integer() ||
            !fs[1].is_number_integer() || fs[0].get<int>() <= 0 || fs[1].get<int>() <= 0) {
            throw fap::InputError("init boxes '" + source + "': key 'frame_size' is " + fs.dump() +
                                  ", expected [width, height] > 0");
        }
        frame_size = {fs[0].get<int>(), fs[1].get<int>()};
    }
    b.frame_size = frame_size;
    try {
        validate_init_boxes(b, frame_size);
    } catch (const fap::InputError& e) {
        throw fap::InputError("'" + source + "': " + e.what());
    }
    return b;
}

InitBoxes load_init_boxes(const std::filesystem::path& path) {
    return parse_init_boxes(fap::read_file(path, "init boxes (a JSON file)"), path.string());
}

std::string format_init_boxes(const InitBoxes& b, cv::Size frame_size) {
    json root = json::object();
    root["version"] = 1;
    if (frame_size.width > 0 && frame_size.height > 0) {
        root["frame_size"] = json::array({frame_size.width, frame_size.height});
    }
    root["left_pupil"] = to_json(b.left_pupil);
    root["right_pupil"] = to_json(b.right_pupil);
    root["left_brow"] = to_json(b.left_brow);
    root["right_brow"] = to_json(b.right_brow);
    root["nose"] = to_json(b.nose);
    root["mouth"] = to_json(b.mouth);
    root["above_lip"] = to_json(b.above_lip);
    root["upper_lip"] = to_json(b.upper_lip);
    root["lower_lip"] = to_json(b.lower_lip);
    root["jaw"] = to_json(b.jaw);
    root["left_corner"] = to_json(b.left_corner);
    root["right_corner"] = to_json(b.right_corner);
    json markers = json::array();
    for (const auto& r : b.jaw_markers) {
        markers.push_back(to_json(r));
    }
    root["jaw_markers"] = markers;
    return root.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void save_init_boxes(const std::filesystem::path& path, const InitBoxes& b, cv::Size frame_size) {
    fap::write_file_atomically(path, format_init_boxes(b, frame_size));
}

}  // namespace tracker
