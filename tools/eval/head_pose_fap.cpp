// SPDX-License-Identifier: MIT
// head_pose_fap: writes a synthetic .fap of known head pose for the closed-loop test: head yaw,
// pitch and roll sweeps (FAP 49, 48, 50) at unrelated periods, jaw openings (FAP 3) on their own
// timing, and the eyeballs fixed in the head (FAP 23-26 masked, 0) or, with --eye-yaw /
// --eye-pitch, glancing in the head on periods of their own (both eyes together). Frame 0 is
// neutral, and the sweeps fade in over the first half second, so a tracker that takes frame 0 as
// its neutral sees the head start from rest.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>
#include <string>

#include "fap/error.hpp"
#include "fap/fap_file.hpp"
#include "fap/program/run_main.hpp"

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::int32_t au(double rad) { return static_cast<std::int32_t>(std::lround(rad * 1e5)); }

int write_head_pose(int argc, char** argv) {
    CLI::App app{
            "head_pose_fap: a .fap with known head yaw/pitch/roll sweeps, jaw openings and "
            "the eyes fixed in the head or glancing in it (closed-loop test input)"};
    std::string out;
    int frames = 200;
    double fps = 25;
    double yaw_deg = 20;
    double pitch_deg = 12;
    double roll_deg = 8;
    int jaw = 300;
    double eye_yaw_deg = 0;
    double eye_pitch_deg = 0;
    app.add_option("output", out, "The .fap file to write")->required();
    app.add_option("--frames", frames, "Frames (default 200)")->check(CLI::Range(2, 100000));
    app.add_option("--fps", fps, "Frame rate (default 25)")->check(CLI::Range(1.0, 1000.0));
    app.add_option("--yaw", yaw_deg, "Peak head yaw, degrees (default 20)")
            ->check(CLI::Range(0.0, 60.0));
    app.add_option("--pitch", pitch_deg, "Peak head pitch, degrees (default 12)")
            ->check(CLI::Range(0.0, 60.0));
    app.add_option("--roll", roll_deg, "Peak head roll, degrees (default 8)")
            ->check(CLI::Range(0.0, 60.0));
    app.add_option("--jaw", jaw, "Peak open_jaw, MNS units (default 300)")
            ->check(CLI::Range(0, 1080));
    app.add_option("--eye-yaw", eye_yaw_deg,
                   "Peak eyeball yaw in the head, degrees (default 0: the eyes fixed)")
            ->check(CLI::Range(0.0, 40.0));
    app.add_option("--eye-pitch", eye_pitch_deg,
                   "Peak eyeball pitch in the head, degrees (default 0)")
            ->check(CLI::Range(0.0, 30.0));
    fap::program::parse_command_line(app, argc, argv);
    fap::FapAnimation anim;
    anim.name = "head_pose";
    anim.fps = fps;
    for (int i = 0; i < frames; ++i) {
        const double t = i / fps;
        const double fade = std::min(1.0, t / 0.5);  // 0 on frame 0
        const double tau = 2 * std::numbers::pi;
        fap::FapFrame f;
        f.frame_number = static_cast<std::uint32_t>(i);
        f.set(49, au(fade * yaw_deg * kDeg * std::sin(tau * t / 4.0)));
        f.set(48, au(fade * pitch_deg * kDeg * std::sin(tau * t / 2.9)));
        f.set(50, au(fade * roll_deg * kDeg * std::sin(tau * t / 5.3)));
        // Jaw openings: half-sine pulses every 1.7 s, 0.8 s long, from 0.4 s on.
        const double ph = std::fmod(std::max(0.0, t - 0.4), 1.7);
        const double open = ph < 0.8 ? std::sin(std::numbers::pi * ph / 0.8) : 0.0;
        f.set(3, static_cast<std::int32_t>(std::lround(jaw * open * (t > 0.4 ? 1.0 : 0.0))));
        // Glances: periods unrelated to the head's (3.3 s sideways, 2.3 s up and down).
        const double eye_yaw = fade * eye_yaw_deg * kDeg * std::sin(tau * t / 3.3);
        const double eye_pitch = fade * eye_pitch_deg * kDeg * std::sin(tau * t / 2.3);
        for (const int eye : {23, 24}) {
            f.set(eye, au(eye_yaw));
        }
        for (const int eye : {25, 26}) {
            f.set(eye, au(eye_pitch));
        }
        anim.frames.push_back(f);
    }
    fap::write_fap_file(out, anim);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return fap::program::run_main("head_pose_fap", argc, argv, write_head_pose);
}
