// SPDX-License-Identifier: MIT
// eval_tracking and compare_fap run as built: known errors, correlations, --where, usage.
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
#include "track_csv.hpp"
#include "tracker/face_tracker.hpp"
#include "tracker/init_boxes.hpp"
#include "tracker_app/tracker_options.hpp"
#include "tracker_node_fixture.hpp"

namespace fs = std::filesystem;
using tracker::app::parse_tracker_options;
using tracker::app::TrackerNodeOptions;

using namespace tracker_node_test;

TEST(EvalTracking, known_errors_are_reported) {
    TempDir dir;
    // GT: 4 frames, pupils 50 px apart (31 at x=100, 36 at x=150), every other point at (i, i).
    std::ofstream gt(dir / "gt.txt");
    gt << "# synthetic\n";
    for (int f = 0; f < 4; ++f) {
        gt << f;
        for (int i = 0; i < 68; ++i) {
            double x = i, y = i;
            if (i == 31) {
                x = 100, y = 80;
            } else if (i == 36) {
                x = 150, y = 80;
            }
            gt << ' ' << x << ' ' << y;
        }
        gt << '\n';
    }
    gt.close();
    // Track: 3.5 (GT 36) off by (3, 4) = 5 px = 10 % IOD in frames 0-2, undefined in frame 3;
    // 8.3 (GT 54) exact; frame 2 is excluded below.
    std::ofstream csv(dir / "t.csv");
    csv << kCsvHeader << '\n';
    for (int f = 0; f < 4; ++f) {
        csv << f << ",tracking,1.000";
        for (const auto p : tracker::app::csv_points()) {
            const auto id = tracker::feature_point_of(p);
            if (id == fap::fp("3.5")) {
                csv << (f == 3 ? ",," : ",153,84");
            } else if (id == fap::fp("8.3")) {
                csv << ",54,54";
            } else {
                csv << ",,";
            }
        }
        csv << ",,,,none,,"                   // no head pose
            << std::string(14, ',') << '\n';  // nor eye corners, nose tip, gaze
    }
    csv.close();
    const auto r = run(EVAL_TRACKING_PATH,
                       {"--track", (dir / "t.csv").string(), "--gt", (dir / "gt.txt").string(),
                        "--frames", "0-3", "--exclude", "2", "--json", (dir / "e.json").string()});
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("fp3.5"), std::string::npos) << r.output;
    const auto j = read_json(dir / "e.json");
    EXPECT_EQ(j["frames_evaluated"], 3);
    const auto& p = j["features"]["3.5"];
    EXPECT_EQ(p["defined"], 2);
    EXPECT_NEAR(p["coverage"].get<double>(), 2.0 / 3, 1e-9);
    EXPECT_NEAR(p["median_px"].get<double>(), 5, 1e-9);
    EXPECT_NEAR(p["mean_iod_pct"].get<double>(), 10, 1e-9);
    EXPECT_NEAR(p["longest_gap_s"].get<double>(), 1.0 / 25, 1e-9);
    EXPECT_NEAR(j["features"]["8.3"]["p90_px"].get<double>(), 0, 1e-9);
    EXPECT_EQ(j["features"]["3.6"]["defined"], 0);
    EXPECT_NEAR(j["groups"]["pupils"]["coverage"].get<double>(), 2.0 / 6, 1e-9);

    const auto bad = run(EVAL_TRACKING_PATH, {"--track", (dir / "t.csv").string(), "--gt",
                                              (dir / "gt.txt").string(), "--frames", "5-1"});
    EXPECT_EQ(bad.code, 2) << bad.output;
    EXPECT_NE(bad.output.find("5-1"), std::string::npos) << bad.output;
}

TEST(CompareFap, correlation_and_error_of_known_files) {
    TempDir dir;
    fap::FapAnimation a, b;
    for (int i = 0; i < 5; ++i) {
        fap::FapFrame fa, fb;
        fa.frame_number = fb.frame_number = static_cast<std::uint32_t>(i);
        fa.set(3, 100 * i);  // open_jaw: b = a / 2 -> corr 1, MAE mean(50 i) = 100
        fb.set(3, 50 * i);
        fa.set(31, 10);  // only in a: ignored
        a.frames.push_back(fa);
        b.frames.push_back(fb);
    }
    fap::write_fap_file(dir / "a.fap", a);
    fap::write_fap_file(dir / "b.fap", b);
    const auto r = run(COMPARE_FAP_PATH, {(dir / "a.fap").string(), (dir / "b.fap").string(),
                                          "--json", (dir / "c.json").string()});
    ASSERT_EQ(r.code, 0) << r.output;
    const auto j = read_json(dir / "c.json");
    EXPECT_EQ(j["frames_paired"], 5);
    EXPECT_NEAR(j["groups"]["2"]["corr"].get<double>(), 1, 1e-9);
    EXPECT_NEAR(j["groups"]["2"]["mae_fapu"].get<double>(), 100, 1e-9);
    // 100 i and 50 i over i = 0..4: population deviations 100 sqrt(2) and 50 sqrt(2).
    EXPECT_NEAR(j["groups"]["2"]["sd_ref"].get<double>(), 100 * std::sqrt(2.0), 1e-9);
    EXPECT_NEAR(j["faps"]["3"]["sd_cand"].get<double>(), 50 * std::sqrt(2.0), 1e-9);
    EXPECT_EQ(j["faps"]["3"]["unit"], "MNS");
    EXPECT_EQ(j["groups"]["4"]["n"], 0);
}

// The --json output may not be either input (it used to replace it and exit 0).
TEST(CompareFap, a_json_output_on_an_input_is_a_usage_error) {
    TempDir dir;
    fap::FapAnimation a;
    a.frames.resize(3);
    a.frames[1].set(3, 100);
    fap::write_fap_file(dir / "j.fap", a);
    const std::string before = file_text(dir / "j.fap");
    fs::create_symlink("j.fap", dir / "l.fap");
    for (const fs::path& json : {dir / "j.fap", dir / "l.fap", dir / "." / "j.fap"}) {
        const auto r = run(COMPARE_FAP_PATH, {(dir / "j.fap").string(), (dir / "j.fap").string(),
                                              "--json", json.string()});
        EXPECT_EQ(r.code, 2) << r.output;
        EXPECT_NE(r.output.find("compare_fap: error: --json '" + json.string() +
                                "' is the reference"),
                  std::string::npos)
                << r.output;
        EXPECT_EQ(file_text(dir / "j.fap"), before);
    }
}

TEST(CompareFap, where_keeps_the_frames_whose_reference_meets_it) {
    TempDir dir;
    fap::FapAnimation a, b;
    for (int i = 0; i < 6; ++i) {
        fap::FapFrame fa, fb;
        fa.frame_number = fb.frame_number = static_cast<std::uint32_t>(i);
        fa.set(48, 10 * i);  // head pitch 0..50: the last two frames are beyond 30
        fa.set(3, 100 * i);
        fb.set(3, i < 4 ? 50 * i : -500);  // right while the pitch is at most 30
        a.frames.push_back(fa);
        b.frames.push_back(fb);
    }
    fap::write_fap_file(dir / "a.fap", a);
    fap::write_fap_file(dir / "b.fap", b);
    const std::string fa = (dir / "a.fap").string(), fb = (dir / "b.fap").string();
    const auto all = run(COMPARE_FAP_PATH, {fa, fb, "--require", "3:corr>=0.9"});
    EXPECT_EQ(all.code, 3) << all.output;
    const auto level = run(COMPARE_FAP_PATH, {fa, fb, "--where", "48<=30", "--require",
                                              "3:corr>=0.9", "--json", (dir / "c.json").string()});
    ASSERT_EQ(level.code, 0) << level.output;
    const auto j = read_json(dir / "c.json");
    EXPECT_EQ(j["frames_paired"], 6);
    EXPECT_EQ(j["frames_kept"], 4);
    EXPECT_NEAR(j["faps"]["3"]["corr"].get<double>(), 1, 1e-9);
    const auto high = run(COMPARE_FAP_PATH,
                          {fa, fb, "--where", "48>=40", "--json", (dir / "d.json").string()});
    ASSERT_EQ(high.code, 0) << high.output;
    EXPECT_EQ(read_json(dir / "d.json")["frames_kept"], 2);
    const auto bad = run(COMPARE_FAP_PATH, {fa, fb, "--where", "48=30"});
    EXPECT_EQ(bad.code, 2) << bad.output;
    EXPECT_NE(bad.output.find("48=30"), std::string::npos) << bad.output;
}

TEST(CompareFap, usage_errors_exit_2_with_one_line) {
    TempDir dir;
    fap::FapAnimation a;
    a.frames.resize(2);
    a.frames[1].frame_number = 1;
    fap::write_fap_file(dir / "a.fap", a);
    const std::string fa = (dir / "a.fap").string();
    // CLI11's own codes were 106 (missing argument), 105 (conversion), 109 (extra), 114 (unknown).
    for (const std::vector<std::string>& args :
         std::vector<std::vector<std::string>>{{},
                                               {fa},
                                               {fa, fa, "--offset", "x"},
                                               {fa, fa, "three"},
                                               {fa, fa, "--bogus"},
                                               {fa, fa, "--require", "3:corr~1"}}) {
        const auto r = run(COMPARE_FAP_PATH, args);
        EXPECT_EQ(r.code, 2) << r.output;
        EXPECT_EQ(r.output.rfind("compare_fap: error: ", 0), 0u) << r.output;
        EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    }
    const auto h = run(COMPARE_FAP_PATH, {"--help"});
    EXPECT_EQ(h.code, 0) << h.output;
    EXPECT_NE(h.output.find("--baseline-first"), std::string::npos) << h.output;
}
