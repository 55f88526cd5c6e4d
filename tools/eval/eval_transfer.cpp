// SPDX-License-Identifier: MIT
// eval_transfer: does the avatar do what the person does? The person's video and the avatar's
// render of the tracker's .fap are measured by one independent landmark model (dlib's 68
// points, Debian libdlib-data; for measuring only) on every Nth frame. Per feature, each side
// relative to its first measured frame and normalised by its own inter-ocular distance, the
// Pearson r between the person's curve and the avatar's. The ceiling is the same measurer on
// the person's video against a noisy copy of itself (Gaussian, seeded).
// Usage: eval_transfer PERSON AVATAR [--every 5] [--start 0] [--avatar-start 0] [--max-frames 0]
//        [--json OUT.json]   (each a video or a folder of images; avatar frame avatar-start + k
//        is person frame start + k).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dlib_landmarks.hpp"
#include "fap/error.hpp"
#include "fap/program/run_main.hpp"
#include "fap/stderr_capture.hpp"
#include "frame_source.hpp"

namespace {

using fap::eval::FrameSource;
using fap::eval::Landmarks;
using fap::eval::mean_of;

constexpr std::size_t kFeatures = 7;
const std::array<const char*, kFeatures> kFeatureNames = {
        "mouth_opening", "mouth_width", "brow_raise", "eye_openness",
        "head_roll",     "head_yaw",    "head_pitch"};
const std::array<const char*, kFeatures> kFeatureWhat = {
        "mouth opening (inner lips 62-66)",  "mouth width (corners 48-54)",
        "brow raise (17-26 above the eyes)", "eye openness (lids)",
        "head roll (eye line, deg)",         "head yaw (nose 30 across 36-45)",
        "head pitch (nose 30 below eyes)"};
using Features = std::array<double, kFeatures>;

/// The features of one face, lengths in its own inter-ocular distances (eye centres), indices
/// 0-based as dlib numbers them. Image y grows downwards; "up" is away from the mouth.
Features features(const Landmarks& l) {
    const cv::Point2d le = mean_of(l, 36, 41);
    const cv::Point2d re = mean_of(l, 42, 47);
    const double iod = cv::norm(re - le);
    const cv::Point2d ex = (re - le) / iod;   // along the eye line
    const cv::Point2d ey(-ex.y, ex.x);        // perpendicular, pointing down the face
    const cv::Point2d mid = 0.5 * (le + re);  // the eye line's middle
    const auto below = [&](const cv::Point2d& p) { return (p - mid).dot(ey) / iod; };
    const auto dist = [&](std::size_t a, std::size_t b) { return cv::norm(l[a] - l[b]) / iod; };
    double brow = 0;
    for (std::size_t k = 17; k <= 26; ++k) {
        brow -= below(l[k]);
    }
    const cv::Point2d outer = l[45] - l[36];
    const double along = (l[30] - l[36]).dot(outer) / outer.dot(outer);
    Features f{};
    f[0] = dist(62, 66);
    f[1] = dist(48, 54);
    f[2] = brow / 10.0;
    f[3] = (dist(37, 41) + dist(38, 40) + dist(43, 47) + dist(44, 46)) / 4.0;
    f[4] = std::atan2(ex.y, ex.x) * 180.0 / CV_PI;
    f[5] = along - 0.5;
    f[6] = below(l[30]);
    return f;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
    const std::size_t n = a.size();
    if (n < 3) {
        return std::nan("");
    }
    double ma = 0, mb = 0;
    for (std::size_t i = 0; i < n; ++i) {
        ma += a[i];
        mb += b[i];
    }
    ma /= static_cast<double>(n);
    mb /= static_cast<double>(n);
    double sab = 0, saa = 0, sbb = 0;
    for (std::size_t i = 0; i < n; ++i) {
        sab += (a[i] - ma) * (b[i] - mb);
        saa += (a[i] - ma) * (a[i] - ma);
        sbb += (b[i] - mb) * (b[i] - mb);
    }
    return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : std::nan("");
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

/// The per-feature curves of one pairing (person against avatar, or against its noisy copy),
/// each side relative to its first measured frame.
struct Pairing {
    std::vector<int> frames;
    std::array<std::vector<double>, kFeatures> a, b;
    std::optional<Features> a0, b0;
    void add(int frame, const Features& fa, const Features& fb) {
        if (!a0) {
            a0 = fa;
            b0 = fb;
        }
        frames.push_back(frame);
        for (std::size_t k = 0; k < kFeatures; ++k) {
            a[k].push_back(fa[k] - (*a0)[k]);
            b[k].push_back(fb[k] - (*b0)[k]);
        }
    }
};

int transfer(int argc, char** argv) {
    CLI::App app{
            "eval_transfer: per feature, Pearson r between the person's dlib-landmark curve and "
            "the avatar's (every Nth frame), beside a ceiling (the person against a noisy copy)"};
    std::string person_path, avatar_path, json_path;
    int every = 5;
    int start = 0;
    int avatar_start = 0;
    int max_frames = 0;
    double sigma = 4.0;
    unsigned seed = 1;
    app.add_option("person", person_path, "The person's input (a video or a folder of images)")
            ->required();
    app.add_option("avatar", avatar_path,
                   "The avatar's render of the tracker's .fap (a video or a folder of images)")
            ->required();
    app.add_option("--every", every, "Measure every Nth frame")
            ->check(CLI::Range(1, 100000))
            ->capture_default_str();
    app.add_option("--start", start,
                   "The person's frame that is the avatar's frame 0 (the tracker's --start-frame)")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
    app.add_option("--avatar-start", avatar_start,
                   "Skip this many avatar frames first (a render of the whole clip's .fap: "
                   "the same as --start)")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
    app.add_option("--max-frames", max_frames, "Stop after this many avatar frames (0: all)")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
    app.add_option("--noise-sigma", sigma, "The ceiling's Gaussian noise, in grey levels")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
    app.add_option("--seed", seed, "The ceiling's noise seed")->capture_default_str();
    app.add_option("--json", json_path, "Write the table and the curves as JSON");
    fap::program::parse_command_line(app, argc, argv);

    FrameSource person(person_path);
    FrameSource avatar(avatar_path);
    for (int i = 0; i < start; ++i) {
        if (!person.skip()) {
            throw fap::InputError("'" + person_path + "' has fewer than --start " +
                                  std::to_string(start) + " frames");
        }
    }
    for (int i = 0; i < avatar_start; ++i) {
        if (!avatar.skip()) {
            throw fap::InputError("'" + avatar_path + "' has fewer than --avatar-start " +
                                  std::to_string(avatar_start) + " frames");
        }
    }
    cv::RNG rng(seed);
    Pairing transfer_pair, ceiling_pair;
    int sampled = 0, no_face_person = 0, no_face_avatar = 0, no_face_noisy = 0;
    cv::Mat gray, noise, noisy;
    for (int k = 0; max_frames == 0 || k < max_frames; ++k) {
        if (k % every != 0) {
            if (!person.skip() || !avatar.skip()) {
                break;
            }
            continue;
        }
        const cv::Mat pf = person.read();
        const cv::Mat af = avatar.read();
        if (pf.empty() || af.empty()) {
            break;
        }
        ++sampled;
        cv::cvtColor(pf, gray, cv::COLOR_BGR2GRAY);
        noise.create(gray.size(), CV_32F);
        rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
        gray.convertTo(noisy, CV_32F);
        noisy += noise;
        noisy.convertTo(noisy, CV_8U);  // saturating
        const auto lp = fap::eval::find_landmarks(gray);
        const auto ln = fap::eval::find_landmarks(noisy);
        cv::Mat agray;
        cv::cvtColor(af, agray, cv::COLOR_BGR2GRAY);
        const auto la = fap::eval::find_landmarks(agray);
        no_face_person += lp ? 0 : 1;
        no_face_avatar += la ? 0 : 1;
        no_face_noisy += ln ? 0 : 1;
        if (lp && la) {
            transfer_pair.add(start + k, features(*lp), features(*la));
        }
        if (lp && ln) {
            ceiling_pair.add(start + k, features(*lp), features(*ln));
        }
    }
    if (sampled == 0) {
        throw fap::InputError("no frames to measure in '" + person_path + "' and '" + avatar_path +
                              "'");
    }

    nlohmann::json out;
    out["person"] = person_path;
    out["avatar"] = avatar_path;
    out["every"] = every;
    out["start"] = start;
    out["avatar_start"] = avatar_start;
    out["frames_sampled"] = sampled;
    out["frames_used"] = transfer_pair.frames.size();
    out["ceiling_frames_used"] = ceiling_pair.frames.size();
    out["skipped_no_face"] = {
            {"person", no_face_person}, {"avatar", no_face_avatar}, {"noisy_copy", no_face_noisy}};
    out["noise_sigma"] = sigma;
    out["seed"] = seed;
    out["frames"] = transfer_pair.frames;
    std::printf(
            "eval_transfer: %d frames sampled (every %d from %d); no face: person %d, "
            "avatar %d, noisy copy %d\n",
            sampled, every, start, no_face_person, no_face_avatar, no_face_noisy);
    std::printf("%-36s %8s %10s %7s\n", "feature", "r", "ceiling r", "frames");
    for (std::size_t f = 0; f < kFeatures; ++f) {
        const double r = pearson(transfer_pair.a[f], transfer_pair.b[f]);
        const double c = pearson(ceiling_pair.a[f], ceiling_pair.b[f]);
        std::printf("%-36s %8.3f %10.3f %7zu\n", kFeatureWhat[f], r, c,
                    transfer_pair.frames.size());
        out["features"][kFeatureNames[f]] = {{"r", number_or_null(r)},
                                             {"ceiling_r", number_or_null(c)},
                                             {"frames", transfer_pair.frames.size()},
                                             {"person", transfer_pair.a[f]},
                                             {"avatar", transfer_pair.b[f]}};
    }
    if (!json_path.empty()) {
        std::ofstream os(json_path);
        os << out.dump(1) << '\n';
        if (!os) {
            throw fap::InputError("cannot write '" + json_path + "'");
        }
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return fap::program::run_main("eval_transfer", argc, argv, transfer);
}
