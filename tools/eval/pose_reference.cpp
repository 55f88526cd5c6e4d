// SPDX-License-Identifier: MIT
// pose_reference: a per-frame head pose from the FG-NET 68-point annotation of franck (PnP of the
// rigid annotated points against a mean 3-D face, f = the image width, frame 0 as zero; see
// pose_reference_core.hpp), written as CSV (frame, yaw_deg, pitch_deg, roll_deg), and a tracker's
// FAPs 48-50 compared with it per axis over frame ranges: r, mean |error|, bias, the longest held
// stretch. --check makes it a test of the reference itself: exit 3 naming each figure that misses.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/fap_file.hpp"
#include "fap/program/run_main.hpp"
#include "pose_reference_core.hpp"

namespace {

using fap::eval::Angles;
using fap::eval::FrameRange;

constexpr double kAuToDeg = 1e-5 * 180.0 / 3.14159265358979323846;

struct Series {
    std::vector<double> yaw, pitch, roll;
    explicit Series(std::size_t n) : yaw(n, NAN), pitch(n, NAN), roll(n, NAN) {}
    [[nodiscard]] const std::vector<double>& axis(int i) const {
        return i == 0 ? yaw : (i == 1 ? pitch : roll);
    }
};

constexpr const char* kAxisName[3] = {"yaw (FAP 49)", "pitch (FAP 48)", "roll (FAP 50)"};

std::string csv_of(const std::vector<fap::eval::ReferencePose>& poses) {
    std::string s = "frame,yaw_deg,pitch_deg,roll_deg\n";
    char row[96];
    for (std::size_t k = 0; k < poses.size(); ++k) {
        if (poses[k].valid) {
            std::snprintf(row, sizeof row, "%zu,%.4f,%.4f,%.4f\n", k, poses[k].angles.yaw,
                          poses[k].angles.pitch, poses[k].angles.roll);
            s += row;
        }
    }
    return s;
}

int reference(int argc, char** argv) {
    CLI::App app{
            "pose_reference: a head-pose reference from the FG-NET 68-point annotation (PnP of "
            "the rigid points against a mean 3-D face), and a tracker's FAPs 48-50 against it"};
    std::string gt_path, csv_path, fap_path;
    int width = 360, height = 288;
    std::size_t zero_frame = 0;
    std::vector<std::size_t> exclude = {3977};
    std::vector<std::string> range_specs;
    std::vector<int> leave_out;
    double focal_px = 0, max_rms_px = 6.0, max_angle = 45.0, max_jitter = 0.5;
    bool check = false;
    std::string numbering_name = "fgnet";
    app.add_option("annotation", gt_path,
                   "The annotation, one line a frame: frame x0 y0 ... x67 y67 (e.g. "
                   "talking_face_gt/franck_gt68_webm360.txt, or dlib_points' output)")
            ->required();
    app.add_option("--numbering", numbering_name,
                   "How the 68 points are numbered: fgnet (the Talking Face annotation) or ibug "
                   "(dlib's 68-point model, as dlib_points writes them)")
            ->check(CLI::IsMember({"fgnet", "ibug"}))
            ->capture_default_str();
    app.add_option("--width", width, "Width of the annotated frames, pixels (the focal length)")
            ->capture_default_str()
            ->check(CLI::Range(1, 100000));
    app.add_option("--height", height, "Height of the annotated frames, pixels")
            ->capture_default_str()
            ->check(CLI::Range(1, 100000));
    app.add_option("--csv", csv_path, "Write the reference pose as CSV ('-': standard output)");
    app.add_option("--fap", fap_path,
                   "A tracker's .fap of the same clip to compare (frame i = record i)");
    app.add_option("--frames", range_specs,
                   "Frame range FIRST-LAST for the figures, repeatable (default: every frame)");
    app.add_option("--zero-frame", zero_frame, "The frame whose pose is zero")
            ->capture_default_str();
    app.add_option("--exclude", exclude,
                   "Frames left out (franck's 3977 is mis-annotated, all points 57 px off)")
            ->capture_default_str();
    app.add_option("--focal-px", focal_px, "Focal length, pixels (default: the width)")
            ->check(CLI::PositiveNumber);
    app.add_option("--leave-out", leave_out,
                   "FG-NET index of a rigid point not to fit, repeatable (a sensitivity check)");
    app.add_option("--max-rms-px", max_rms_px,
                   "A fit with a larger reprojection error is left out, pixels")
            ->capture_default_str()
            ->check(CLI::PositiveNumber);
    app.add_flag(
            "--check", check,
            "Check the reference itself: frame zero is 0, every angle within --max-angle, "
            "the frame noise within --max-jitter, 99 % of the frames fitted (exit 3 on a miss)");
    app.add_option("--max-angle", max_angle, "--check: largest |angle|, degrees")
            ->capture_default_str()
            ->check(CLI::PositiveNumber);
    app.add_option("--max-jitter", max_jitter, "--check: largest frame noise per axis, degrees")
            ->capture_default_str()
            ->check(CLI::PositiveNumber);
    fap::program::parse_command_line(app, argc, argv);
    std::vector<FrameRange> ranges;
    for (const std::string& s : range_specs) {
        ranges.push_back(fap::eval::parse_frame_range(s));
    }
    const auto frames = fap::eval::read_fgnet_68(gt_path);
    const std::size_t n = frames.size();
    if (ranges.empty()) {
        ranges.push_back({0, n - 1});
    }
    for (const FrameRange& r : ranges) {
        if (r.last >= n) {
            throw fap::UsageError("--frames " + std::to_string(r.first) + "-" +
                                  std::to_string(r.last) + " goes beyond the " + std::to_string(n) +
                                  " annotated frames (0-" + std::to_string(n - 1) + ")");
        }
    }
    fap::eval::ReferenceOptions opt;
    opt.numbering =
            numbering_name == "ibug" ? fap::eval::Numbering::ibug : fap::eval::Numbering::fgnet;
    opt.zero_frame = zero_frame;
    opt.max_rms_px = max_rms_px;
    opt.exclude = exclude;
    opt.leave_out = leave_out;
    auto camera = fap::eval::Camera::for_image(width, height);
    if (focal_px > 0) {
        camera.f = focal_px;
    }
    const auto poses = fap::eval::reference_poses(frames, camera, opt);
    if (csv_path == "-") {
        std::fputs(csv_of(poses).c_str(), stdout);
    } else if (!csv_path.empty()) {
        fap::write_file_atomically(csv_path, csv_of(poses));
    }
    Series ref(n);
    std::vector<double> rms;
    for (std::size_t k = 0; k < n; ++k) {
        if (poses[k].valid) {
            ref.yaw[k] = poses[k].angles.yaw;
            ref.pitch[k] = poses[k].angles.pitch;
            ref.roll[k] = poses[k].angles.roll;
            rms.push_back(poses[k].rms_px);
        }
    }
    const std::size_t valid = rms.size();
    std::sort(rms.begin(), rms.end());
    std::FILE* out = csv_path == "-" ? stderr : stdout;
    std::fprintf(out,
                 "reference: %zu frames, %zu fitted (%zu excluded), zero frame %zu, f %.0f px; "
                 "reprojection error median %.2f px, max %.2f px\n",
                 n, valid, exclude.size(), zero_frame, camera.f, valid > 0 ? rms[valid / 2] : NAN,
                 valid > 0 ? rms.back() : NAN);
    // Relative angles hide it, but a tracker that builds its face model from the neutral frame
    // as if it were square to the camera misreads pitch under yaw when it is not (docs/eval.md).
    if (const auto a =
                fap::eval::camera_pose(frames[zero_frame], camera, opt.numbering, max_rms_px)) {
        std::fprintf(out, "the zero frame against the camera: yaw %.1f pitch %.1f roll %.1f deg\n",
                     a->yaw, a->pitch, a->roll);
    }
    int missed = 0;
    const auto verdict = [&](bool ok, const std::string& what) {
        if (check) {
            std::fprintf(out, "%s %s\n", ok ? "ok  " : "FAIL", what.c_str());
            missed += ok ? 0 : 1;
        } else {
            std::fprintf(out, "  %s\n", what.c_str());
        }
    };
    char text[256];
    for (int a = 0; a < 3; ++a) {
        const auto& s = ref.axis(a);
        double lo = INFINITY, hi = -INFINITY;
        for (const double v : s) {
            if (std::isfinite(v)) {
                lo = std::min(lo, v);
                hi = std::max(hi, v);
            }
        }
        std::snprintf(text, sizeof text, "%s range %.2f .. %.2f deg (|angle| <= %.1f)",
                      kAxisName[a], lo, hi, max_angle);
        verdict(std::max(std::abs(lo), std::abs(hi)) <= max_angle, text);
        for (const FrameRange& r : ranges) {
            const double noise = fap::eval::frame_noise(s, r);
            std::snprintf(text, sizeof text, "%s frame noise %zu-%zu: %.3f deg (<= %.2f)",
                          kAxisName[a], r.first, r.last, noise, max_jitter);
            verdict(std::isfinite(noise) && noise <= max_jitter, text);
        }
    }
    const auto& z = poses[zero_frame];
    std::snprintf(text, sizeof text, "the zero frame %zu is 0 (%.2g %.2g %.2g deg)", zero_frame,
                  z.angles.yaw, z.angles.pitch, z.angles.roll);
    verdict(z.valid && z.angles.yaw == 0 && z.angles.pitch == 0 && z.angles.roll == 0, text);
    std::snprintf(text, sizeof text, "%zu of %zu frames fitted (>= 99 %%)", valid,
                  n - std::min(n, exclude.size()));
    verdict(static_cast<double>(valid) >=
                    0.99 * static_cast<double>(n - std::min(n, exclude.size())),
            text);

    if (!fap_path.empty()) {
        const fap::FapAnimation anim = fap::read_fap_file(fap_path);
        Series cand(n);
        for (std::size_t k = 0; k < std::min(n, anim.frames.size()); ++k) {
            const fap::FapFrame& f = anim.frames[k];
            cand.yaw[k] = f.has(49) ? f.value(49) * kAuToDeg : NAN;
            cand.pitch[k] = f.has(48) ? f.value(48) * kAuToDeg : NAN;
            cand.roll[k] = f.has(50) ? f.value(50) * kAuToDeg : NAN;
        }
        std::fprintf(out, "\n%s (%zu frames) against the reference; error = tracker - reference\n",
                     fap_path.c_str(), anim.frames.size());
        if (zero_frame < anim.frames.size()) {
            std::fprintf(out, "the tracker at the zero frame: yaw %.2f pitch %.2f roll %.2f deg\n",
                         cand.yaw[zero_frame], cand.pitch[zero_frame], cand.roll[zero_frame]);
        }
        std::fprintf(out,
                     "| frames | axis | n | r | mean abs error (deg) | bias (deg) | "
                     "longest hold (frames, from) | reference noise (deg) |\n"
                     "|---|---|---|---|---|---|---|---|\n");
        for (const FrameRange& r : ranges) {
            for (int a = 0; a < 3; ++a) {
                const auto f = fap::eval::compare_axis(ref.axis(a), cand.axis(a), r);
                std::fprintf(
                        out, "| %zu-%zu | %s | %zu | %.3f | %.2f | %+.2f | %zu (%zu) | %.3f |\n",
                        r.first, r.last, kAxisName[a], f.n, f.r, f.mean_abs, f.bias, f.longest_hold,
                        f.longest_hold_from, fap::eval::frame_noise(ref.axis(a), r));
            }
        }
    }
    return missed > 0 ? 3 : 0;
}

}  // namespace

int main(int argc, char** argv) {
    return fap::program::run_main("pose_reference", argc, argv, reference);
}
