// SPDX-License-Identifier: MIT
// degrade_video: writes a degraded copy of a video (eval_robustness's conditions: dim room,
// low-bit-rate H.264, noise, face size, roll, absence) as a folder of gray PNG frames, so a
// user can run tracker_node and player_node on exactly what the harness scores.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>
#include <string>

#include "condition_families.hpp"
#include "degraded_video.hpp"
#include "fap/error.hpp"
#include "fap/program/run_main.hpp"

namespace {

std::string frame_name(const std::filesystem::path& dir, int n) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%06d.png", n);
    return (dir / buf).string();
}

int degrade(int argc, char** argv) {
    using tracker::test::DegradationKind;
    CLI::App app{
            "degrade_video: a degraded copy of a video as gray PNG frames <OUT_DIR>/000000.png, "
            "... (for tracker_node --input OUT_DIR). The roll turns about the frame centre; "
            "absence inserts 50 black frames before --absence-at. --family FAMILY --seed S --draw "
            "N writes the condition eval_robustness --families draws as FAMILY.N."};
    std::string input;
    std::filesystem::path out_dir;
    std::string condition;
    int max_frames = 0;
    int absence_at = 250;
    std::string names;
    for (const auto& d : tracker::test::degradations()) {
        names += (names.empty() ? "" : ", ") + d.name;
    }
    app.add_option("input", input, "Video file")->required()->check(CLI::ExistingFile);
    app.add_option("out_dir", out_dir, "Folder for the frames (created; must not hold frames)")
            ->required();
    std::string family;
    std::uint64_t seed = 1;
    int draw = 0;
    std::string family_names;
    for (const auto& f : tracker::test::condition_families()) {
        family_names += (family_names.empty() ? "" : ", ") + f.name;
    }
    auto* cond_opt = app.add_option("--condition", condition, "One of: " + names);
    auto* family_opt = app.add_option("--family", family,
                                      "Or a condition drawn from a family (eval_robustness "
                                      "--families): one of " +
                                              family_names);
    cond_opt->excludes(family_opt);
    app.add_option("--seed", seed, "--family: the seed of the draw")->capture_default_str();
    app.add_option("--draw", draw,
                   "--family: which draw (0-based), as eval_robustness numbers them")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
    app.add_option("--max-frames", max_frames, "Stop after this many source frames (0: all)")
            ->check(CLI::NonNegativeNumber);
    app.add_option("--absence-at", absence_at, "absence: source frame the black frames precede")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
    fap::program::parse_command_line(app, argc, argv);

    const tracker::test::Degradation* deg = nullptr;
    tracker::test::Degradation drawn;
    if (!family.empty()) {
        try {
            drawn = tracker::test::draw_condition(family, seed, draw);
        } catch (const std::invalid_argument&) {
            throw fap::UsageError("--family '" + family + "' is not one of: " + family_names);
        }
        deg = &drawn;
    } else if (condition.empty()) {
        throw fap::UsageError("--condition or --family is required");
    }
    for (const auto& d : tracker::test::degradations()) {
        deg = d.name == condition ? &d : deg;
    }
    if (deg == nullptr) {
        throw fap::UsageError("--condition '" + condition + "' is not one of: " + names);
    }
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec || std::filesystem::exists(frame_name(out_dir, 0))) {
        throw fap::InputError("cannot use '" + out_dir.string() + "' as the frame folder (" +
                              (ec ? ec.message() : std::string("it already holds frames")) + ")");
    }
    cv::VideoCapture cap(input);
    cv::Mat frame;
    if (!cap.isOpened() || !cap.read(frame)) {
        throw fap::InputError("cannot read a frame from '" + input + "'");
    }
    const cv::Size size = frame.size();
    tracker::test::FrameDegrader degrader(
            *deg, size,
            {0.5f * static_cast<float>(size.width), 0.5f * static_cast<float>(size.height)});
    cv::Mat out;
    int written = 0;
    const auto write = [&](const cv::Mat& img) {
        const std::string path = frame_name(out_dir, written);
        if (!cv::imwrite(path, img)) {
            throw std::runtime_error("cannot write '" + path + "'");
        }
        ++written;
    };
    for (int n = 0; !frame.empty() && (max_frames == 0 || n < max_frames); ++n) {
        if (deg->kind == DegradationKind::Absence && n == absence_at) {
            for (int i = 0; i < tracker::test::kAbsenceFrames; ++i) {
                write(cv::Mat::zeros(degrader.size(), CV_8UC1));
            }
        }
        if (degrader.feeds(n)) {  // a halved frame rate writes every second frame
            degrader.apply_bgr(frame, out);
            write(out);
        }
        if (!cap.read(frame)) {
            frame.release();
        }
    }
    std::printf("degrade_video: %d frames (%s: %s) -> %s\n", written, deg->name.c_str(),
                deg->what.c_str(), out_dir.string().c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return fap::program::run_main("degrade_video", argc, argv, degrade);
}
