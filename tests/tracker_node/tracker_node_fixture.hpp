// SPDX-License-Identifier: MIT
// What the tracker_node tests share: parsing options, running the built binary, synthetic
// faces and videos, the boxes and the CSV header.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "dds_domain.hpp"
#include "fap/error.hpp"
#include "fap/fap_codec.hpp"
#include "fap/fap_file.hpp"
#include "fap/latency.hpp"
#include "fap/loss_recovery.hpp"
#include "fap/texture_points.hpp"
#include "fap/transport/transport.hpp"
#include "temp_folder.hpp"
#include "tracker/init_boxes.hpp"
#include "tracker_app/tracker_options.hpp"

namespace fs = std::filesystem;
using tracker::app::parse_tracker_options;
using tracker::app::TrackerNodeOptions;

namespace tracker_node_test {

inline TrackerNodeOptions parse(std::vector<std::string> args) {
    args.insert(args.begin(), "tracker_node");
    std::vector<const char*> argv;
    for (const auto& a : args) {
        argv.push_back(a.c_str());
    }
    return parse_tracker_options(static_cast<int>(argv.size()), argv.data());
}

// The UsageError message for `args`; fails the test when parsing succeeds.
inline std::string usage_error(const std::vector<std::string>& args) {
    try {
        (void)parse(args);
    } catch (const fap::UsageError& e) {
        return e.what();
    }
    ADD_FAILURE() << "no UsageError";
    return {};
}

using TempDir = fap::testing::TempFolder;

struct ProcessResult {
    int code = -1;
    std::string output;  // stdout and stderr together
};

inline std::string quote(const std::string& s) {
    std::string q = "'";
    for (const char c : s) {
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    }
    return q + "'";
}

inline ProcessResult run(const std::string& exe, const std::vector<std::string>& args) {
    std::string cmd = quote(exe);
    for (const auto& a : args) {
        cmd += " " + quote(a);
    }
    cmd += " 2>&1";
    ProcessResult r;
    FILE* p = ::popen(cmd.c_str(), "r");
    if (p == nullptr) {
        return r;
    }
    std::array<char, 4096> buf{};
    std::size_t n = 0;
    while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) {
        r.output.append(buf.data(), n);
    }
    const int status = ::pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

inline std::vector<std::string> read_lines(const fs::path& p) {
    std::ifstream in(p);
    std::vector<std::string> lines;
    std::string l;
    while (std::getline(in, l)) {
        lines.push_back(l);
    }
    return lines;
}

inline nlohmann::json read_json(const fs::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
}

// Files in `dir` whose name contains ".partial": left-overs of an interrupted output.
inline std::vector<std::string> partial_files(const fs::path& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir)) {
        if (e.path().filename().string().find(".partial") != std::string::npos) {
            out.push_back(e.path().string());
        }
    }
    return out;
}

// A cartoon frontal face on a 240x200 frame: skin ellipse, white eyes with dark irises, dark
// brows, a dark mouth line between red lips, a nose shadow. `dy` shifts the whole face, `open`
// opens the mouth (pixels).
inline cv::Mat synthetic_face(int dx, int dy, int open) {
    cv::Mat img(200, 240, CV_8UC3, cv::Scalar(90, 110, 60));
    const cv::Point c(120 + dx, 100 + dy);
    cv::ellipse(img, c, {62, 80}, 0, 0, 360, {150, 175, 215}, cv::FILLED, cv::LINE_AA);
    for (const int side : {-1, 1}) {
        const cv::Point eye = c + cv::Point(side * 24, -18);
        cv::ellipse(img, eye, {12, 6}, 0, 0, 360, {245, 245, 245}, cv::FILLED, cv::LINE_AA);
        cv::circle(img, eye, 5, {40, 30, 20}, cv::FILLED, cv::LINE_AA);
        cv::circle(img, eye, 2, {5, 5, 5}, cv::FILLED, cv::LINE_AA);
        cv::ellipse(img, eye + cv::Point(0, -14), {15, 4}, 0, 180, 360, {30, 30, 40}, 3,
                    cv::LINE_AA);
    }
    cv::line(img, c + cv::Point(0, -10), c + cv::Point(-4, 16), {110, 130, 170}, 2, cv::LINE_AA);
    cv::ellipse(img, c + cv::Point(0, 18), {8, 4}, 0, 0, 180, {90, 100, 140}, 2, cv::LINE_AA);
    const cv::Point mouth = c + cv::Point(0, 42);
    cv::ellipse(img, mouth + cv::Point(0, -3), {22, 5}, 0, 180, 360, {70, 70, 170}, cv::FILLED,
                cv::LINE_AA);
    cv::rectangle(img, mouth + cv::Point(-20, 0), mouth + cv::Point(20, open), {30, 20, 60},
                  cv::FILLED);
    cv::ellipse(img, mouth + cv::Point(0, open + 3), {20, 6}, 0, 0, 180, {70, 70, 170}, cv::FILLED,
                cv::LINE_AA);
    return img;
}

// Init boxes matching synthetic_face(0, 0, 0), as a user would place them.
inline tracker::InitBoxes synthetic_boxes() {
    tracker::InitBoxes b;
    b.left_pupil = {144 - 7, 82 - 7, 14, 14};  // subject's left = image right
    b.right_pupil = {96 - 7, 82 - 7, 14, 14};
    b.left_brow = {144 - 8, 64 - 5, 16, 10};
    b.right_brow = {96 - 8, 64 - 5, 16, 10};
    b.nose = {120 - 12, 88, 24, 34};
    b.mouth = {120 - 30, 124, 60, 34};
    tracker::split_mouth_box(b);
    return b;
}

// Writes an `n`-frame synthetic clip (MJPG .avi) with a little head and mouth motion.
inline fs::path write_synthetic_video(const fs::path& dir, int n) {
    const fs::path path = dir / "face.avi";
    cv::VideoWriter w(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                      25, {240, 200});
    EXPECT_TRUE(w.isOpened());
    for (int i = 0; i < n; ++i) {
        w.write(synthetic_face(i % 3 - 1, (i / 3) % 2, (i % 5 == 4) ? 6 : 0));
    }
    return path;
}

inline const char* const kCsvHeader =
        "frame,state,confidence,fp3_5_x,fp3_5_y,fp3_6_x,fp3_6_y,fp3_1_x,fp3_1_y,fp3_2_x,fp3_2_y,"
        "fp3_3_x,fp3_3_y,fp3_4_x,fp3_4_y,fp4_1_x,fp4_1_y,fp4_2_x,fp4_2_y,fp4_3_x,fp4_3_y,"
        "fp4_4_x,fp4_4_y,fp4_5_x,fp4_5_y,fp4_6_x,fp4_6_y,fp8_1_x,fp8_1_y,fp8_2_x,fp8_2_y,"
        "fp8_3_x,fp8_3_y,fp8_4_x,fp8_4_y,fp2_2_x,fp2_2_y,fp2_3_x,fp2_3_y,fp9_15_x,fp9_15_y,"
        "yaw,pitch,roll,pose,pose_hidden,pose_rms_px,fp3_7_x,fp3_7_y,fp3_11_x,fp3_11_y,fp3_8_x,"
        "fp3_8_y,fp3_12_x,fp3_12_y,fp9_3_x,fp9_3_y,gaze_left_yaw,gaze_left_pitch,gaze_right_yaw,"
        "gaze_right_pitch";

inline std::string file_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace tracker_node_test
