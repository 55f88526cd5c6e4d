// SPDX-License-Identifier: MIT
// tracker_app: tracker_node's options, its CSV and points outputs and its video source.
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
#include "points_out.hpp"
#include "temp_folder.hpp"
#include "track_csv.hpp"
#include "tracker/init_boxes.hpp"
#include "tracker_app/tracker_options.hpp"
#include "tracker_node_fixture.hpp"
#include "video_source.hpp"

namespace fs = std::filesystem;
using tracker::app::parse_tracker_options;
using tracker::app::TrackerNodeOptions;

using namespace tracker_node_test;

// ---------------------------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------------------------

TEST(TrackerNodeOptions, minimal_run_gets_defaults) {
    const auto o = parse({"--input", "a.webm", "--auto-init", "--fap-out", "o.fap"});
    EXPECT_EQ(o.input, "a.webm");
    EXPECT_TRUE(o.auto_init);
    EXPECT_EQ(o.fap_out, fs::path("o.fap"));
    EXPECT_EQ(o.max_frames, 0);
    EXPECT_EQ(o.start_frame, 0);
    EXPECT_EQ(o.face_id, "face0");
    EXPECT_FALSE(o.publish);
    EXPECT_EQ(o.log_level, fap::program::LogLevel::Info);
    EXPECT_EQ(o.neutral_yaw_deg, 0.0);  // the paper's frontal neutral
    EXPECT_FALSE(o.help.has_value());
}

TEST(TrackerNodeOptions, the_neutral_yaw_is_a_number_or_measured) {
    const std::vector<std::string> base{"--input", "a.webm", "--auto-init", "--fap-out", "o.fap"};
    auto with = [&](const char* v) {
        std::vector<std::string> a = base;
        a.insert(a.end(), {"--neutral-yaw", v});
        return a;
    };
    EXPECT_EQ(parse(with("-10.5")).neutral_yaw_deg, -10.5);
    EXPECT_FALSE(parse(with("auto")).neutral_yaw_deg.has_value());
}

TEST(TrackerNodeOptions, all_flags_are_read) {
    const auto o = parse(
            {"--input",        "camera:1",   "--init",        "b.json", "--init-out",   "b2.json",
             "--face-id",      "alice",      "--fap-out",     "o.fap",  "--track-out",  "t.csv",
             "--overlay",      "o.mp4",      "--stats-json",  "s.json", "--points-out", "p.json",
             "--max-frames",   "10",         "--start-frame", "5",      "--fps",        "30",
             "--publish",      "--realtime", "--dds-config",  "lo.xml", "--domain",     "7",
             "--wait-readers", "1",          "--log-level",   "debug"});
    EXPECT_EQ(o.init_path, fs::path("b.json"));
    EXPECT_FALSE(o.auto_init);
    EXPECT_EQ(o.init_out, fs::path("b2.json"));
    EXPECT_EQ(o.face_id, "alice");
    EXPECT_EQ(o.track_out, fs::path("t.csv"));
    EXPECT_EQ(o.overlay, fs::path("o.mp4"));
    EXPECT_EQ(o.stats_json, fs::path("s.json"));
    EXPECT_EQ(o.points_out, fs::path("p.json"));
    EXPECT_EQ(o.max_frames, 10);
    EXPECT_EQ(o.start_frame, 5);
    EXPECT_DOUBLE_EQ(o.fps, 30);
    EXPECT_TRUE(o.publish);
    EXPECT_TRUE(o.realtime);
    EXPECT_EQ(o.dds_config, fs::path("lo.xml"));
    EXPECT_EQ(o.domain, 7);
    EXPECT_EQ(o.wait_readers, 1);
    EXPECT_EQ(o.log_level, fap::program::LogLevel::Debug);
}

TEST(TrackerNodeOptions, help_lists_every_flag) {
    const auto o = parse({"--help"});
    ASSERT_TRUE(o.help.has_value());
    for (const char* flag :
         {"--input",      "--init",         "--auto-init", "--init-out",   "--face-id",
          "--fap-out",    "--track-out",    "--overlay",   "--max-frames", "--start-frame",
          "--stats-json", "--points-out",   "--publish",   "--dds-config", "--domain",
          "--secure",     "--log-level",    "--fps",       "--realtime",   "--wait-readers",
          "--wire",       "--intra-period", "--fap-quant", "--loop",       "--neutral-yaw"}) {
        EXPECT_NE(o.help->find(flag), std::string::npos) << flag;
    }
}

TEST(TrackerNodeOptions, errors_name_the_flag_and_value) {
    const std::vector<std::string> base{"--input", "a.webm", "--auto-init", "--fap-out", "o.fap"};
    auto with = [&](std::vector<std::string> extra) {
        std::vector<std::string> a = base;
        a.insert(a.end(), extra.begin(), extra.end());
        return usage_error(a);
    };
    struct Case {
        std::vector<std::string> extra;
        std::vector<std::string> expect;  // substrings of the message
    };
    const std::vector<Case> cases{
            {{"--max-frames", "abc"}, {"--max-frames", "abc", "integer"}},
            {{"--max-frames", "-3"}, {"--max-frames", "-3"}},
            {{"--start-frame", "-1"}, {"--start-frame", "-1"}},
            {{"--start-frame", "1.5"}, {"--start-frame", "1.5"}},
            {{"--fps", "0.5"}, {"--fps", "0.5"}},
            {{"--fps", "fast"}, {"--fps", "fast"}},
            {{"--domain", "231"}, {"--domain", "231"}},
            {{"--domain", "x"}, {"--domain", "x"}},
            {{"--log-level", "loud"}, {"--log-level", "loud"}},
            {{"--face-id", "a b"}, {"--face-id", "a b"}},
            {{"--dds-config", "x.xml"}, {"--dds-config", "x.xml", "--publish"}},
            {{"--wait-readers", "2"}, {"--wait-readers", "2", "--publish"}},
            {{"--secure", "pki"}, {"--secure", "pki", "--publish"}},
            {{"--publish", "--secure", ""}, {"--secure", "''"}},
            {{"--track-out", "o.fap"}, {"--fap-out", "--track-out", "o.fap"}},
            {{"--overlay", "a.webm"}, {"--overlay", "a.webm", "--input"}},
            {{"--track-out", ""}, {"--track-out", "''"}},
            {{"--bogus"}, {"--bogus"}},
            {{"--init", "b.json"}, {"--init", "--auto-init"}},
            {{"--publish", "--wire", "mpeg"}, {"--wire", "'mpeg'", "coded or raw"}},
            {{"--wire", "raw"}, {"--wire", "--publish"}},
            {{"--publish", "--intra-period", "-1"}, {"--intra-period", "-1"}},
            {{"--publish", "--fap-quant", "32"}, {"--fap-quant", "32"}},
            {{"--publish", "--fap-quant", "q"}, {"--fap-quant", "q", "0..31"}},
            {{"--publish", "--wire", "raw", "--fap-quant", "2"}, {"--fap-quant", "--wire coded"}},
            {{"--loop"}, {"--loop", "a.webm"}},
            {{"--neutral-yaw", "30"}, {"--neutral-yaw", "'30'", "auto", "-25..25"}},
            {{"--neutral-yaw", "left"}, {"--neutral-yaw", "'left'"}},
            {{"--neutral-yaw", "5deg"}, {"--neutral-yaw", "'5deg'"}},
    };
    for (const Case& c : cases) {
        const std::string msg = with(c.extra);
        for (const std::string& e : c.expect) {
            EXPECT_NE(msg.find(e), std::string::npos)
                    << "args " << c.extra[0] << ": '" << msg << "' lacks '" << e << "'";
        }
    }
}

// No output may be another output or an input, the derived "<stem>_neutral.png" of --points-out
// included; compared by identity, so "./x" and "x" are one file.
TEST(TrackerNodeOptions, outputs_on_inputs_or_on_each_other_are_usage_errors) {
    const std::vector<std::string> base{"--input", "a.webm", "--init", "boxes.json"};
    struct Case {
        std::vector<std::string> extra;
        std::string expect;
    };
    const std::vector<Case> cases{
            {{"--track-out", "boxes.json"}, "--track-out 'boxes.json' is the --init"},
            {{"--stats-json", "boxes.json"}, "--stats-json 'boxes.json' is the --init"},
            {{"--points-out", "boxes.json"}, "--points-out 'boxes.json' is the --init"},
            {{"--init-out", "./boxes.json"},
             "--init-out './boxes.json' is the --init 'boxes.json'"},
            {{"--fap-out", "sub/../a.webm"}, "--fap-out 'sub/../a.webm' is the --input 'a.webm'"},
            {{"--points-out", "p.json", "--track-out", "p_neutral.png"},
             "--track-out 'p_neutral.png' and --points-out's image 'p_neutral.png' are the same "
             "file"},
            {{"--points-out", "p.json", "--overlay", "./p_neutral.png"},
             "--overlay './p_neutral.png'"},
            {{"--fap-out", "t.fap", "--stats-json", "./t.fap"},
             "--fap-out 't.fap' and --stats-json './t.fap' are the same file"},
    };
    for (const Case& c : cases) {
        std::vector<std::string> args = base;
        args.insert(args.end(), c.extra.begin(), c.extra.end());
        const std::string msg = usage_error(args);
        EXPECT_NE(msg.find(c.expect), std::string::npos)
                << "'" << msg << "' lacks '" << c.expect << "'";
    }
    // Streams are not files that could be overwritten: two outputs into /dev/null are fine.
    EXPECT_NO_THROW((void)parse({"--input", "a.webm", "--auto-init", "--fap-out", "/dev/null",
                                 "--stats-json", "/dev/null"}));
}

TEST(TrackerNodeOptions, the_wire_is_coded_unless_told) {
    const auto coded = parse({"--input", "a.webm", "--auto-init", "--publish"});
    EXPECT_EQ(coded.wire, tracker::app::Wire::Coded);
    EXPECT_EQ(coded.intra_period, 25);
    EXPECT_EQ(coded.fap_quant, 1);
    const auto tuned = parse({"--input", "a.webm", "--auto-init", "--publish", "--intra-period",
                              "50", "--fap-quant", "0"});
    EXPECT_EQ(tuned.intra_period, 50);
    EXPECT_EQ(tuned.fap_quant, 0);
    EXPECT_EQ(parse({"--input", "a.webm", "--auto-init", "--publish", "--wire", "raw"}).wire,
              tracker::app::Wire::Raw);
}

TEST(TrackerNodeOptions, a_fap_input_is_replayed_onto_dds) {
    const auto o = parse({"--input", "anim.FAP", "--publish", "--loop", "--face-id", "x"});
    EXPECT_TRUE(tracker::app::is_fap_input(o.input));
    EXPECT_TRUE(o.loop);
    EXPECT_FALSE(tracker::app::is_fap_input("clip.webm"));
    // No init boxes needed; what only a video has is refused, naming the flag.
    EXPECT_NE(usage_error({"--input", "a.fap"}).find("--publish"), std::string::npos);
    for (const std::vector<std::string>& extra : {std::vector<std::string>{"--auto-init"},
                                                  {"--overlay", "o.mp4"},
                                                  {"--fap-out", "b.fap"},
                                                  {"--init", "b.json"},
                                                  {"--smooth"}}) {
        std::vector<std::string> args{"--input", "a.fap", "--publish"};
        args.insert(args.end(), extra.begin(), extra.end());
        const std::string msg = usage_error(args);
        EXPECT_NE(msg.find(extra[0] + " needs a video --input"), std::string::npos) << msg;
    }
}

TEST(TrackerNodeOptions, missing_essentials_are_usage_errors) {
    EXPECT_NE(usage_error({"--auto-init", "--fap-out", "o.fap"}).find("--input"),
              std::string::npos);
    EXPECT_NE(usage_error({"--input", "a.webm", "--fap-out", "o.fap"}).find("--auto-init"),
              std::string::npos);
    EXPECT_NE(usage_error({"--input", "a.webm", "--auto-init"}).find("nothing to do"),
              std::string::npos);
    EXPECT_NE(usage_error({"--input", "a.webm", "--auto-init", "--fap-out"}).find("--fap-out"),
              std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Output adapters
// ---------------------------------------------------------------------------------------------

TEST(TrackCsv, header_lists_the_19_points_in_order) {
    EXPECT_EQ(tracker::app::track_csv_header(), kCsvHeader);
}

TEST(TrackCsv, undefined_points_give_empty_cells) {
    tracker::TrackResult r;
    r.state = tracker::TrackState::EyeClosed;
    r.confidence = 0.5f;
    r.point(tracker::TrackedPoint::LeftPupil) = cv::Point2f(10.25f, 20.5f);
    r.point(tracker::TrackedPoint::NoseBase) = cv::Point2f(1, 2);
    const std::string row = tracker::app::track_csv_row(7, r);
    EXPECT_EQ(row.rfind("7,eye_closed,0.500,10.25,20.50,,,", 0), 0u) << row;
    EXPECT_NE(row.find(",1.00,2.00,,,,none,,"), std::string::npos) << row;
    EXPECT_EQ(row.substr(row.size() - 14), std::string(14, ',')) << row;  // corners, tip, gaze
    EXPECT_EQ(std::count(row.begin(), row.end(), ','), 60);
}

TEST(TrackCsv, head_pose_columns_are_degrees_state_and_hidden_sides) {
    tracker::TrackResult r;
    r.state = tracker::TrackState::Tracking;
    r.head_pose.state = tracker::HeadPoseState::Held;
    r.head_pose.smooth_yaw_rad = static_cast<float>(-32.5 * CV_PI / 180);
    r.head_pose.smooth_pitch_rad = static_cast<float>(10 * CV_PI / 180);
    r.head_pose.smooth_roll_rad = static_cast<float>(-4 * CV_PI / 180);
    r.head_pose.right_hidden = true;
    r.head_pose.residual_px = 0.75f;
    r.eye_corners[1] = cv::Point2f(5.5f, 6.25f);
    r.gaze_rad[1] = cv::Point2f(static_cast<float>(-10 * CV_PI / 180), 0);
    const std::string row = tracker::app::track_csv_row(3, r);
    EXPECT_NE(row.find(",-32.50,10.00,-4.00,held,right,0.75,,,5.50,6.25,,,,,,,,,-10.00,0.00"),
              std::string::npos)
            << row;
    EXPECT_EQ(std::count(row.begin(), row.end(), ','), 60);
}

TEST(PointsOut, writes_the_texture_points_schema_and_the_image) {
    TempDir dir;
    fap::FeaturePointSet pts;
    pts.set(fap::fp("3.5"), {150.5, 80.25, 0});
    pts.set(fap::fp("8.4"), {100, 130, 0});
    pts.set(fap::fp("2.1"), {120, 400, 0});  // outside the image: left out
    const cv::Mat img(200, 240, CV_8UC3, cv::Scalar(1, 2, 3));
    tracker::app::write_points_out(dir / "pts.json", pts, img);
    const auto j = read_json(dir / "pts.json");
    EXPECT_EQ(j["image"], "pts_neutral.png");
    EXPECT_EQ(j["width"], 240);
    EXPECT_EQ(j["height"], 200);
    EXPECT_EQ(j["points"].size(), 2u);
    EXPECT_DOUBLE_EQ(j["points"]["3.5"][0].get<double>(), 150.5);
    EXPECT_DOUBLE_EQ(j["points"]["3.5"][1].get<double>(), 80.25);
    // The reader the player uses accepts it.
    const fap::TexturePoints tp = fap::read_texture_points(dir / "pts.json");
    EXPECT_EQ(tp.image, "pts_neutral.png");
    EXPECT_EQ(tp.points.count(), 2);
    EXPECT_DOUBLE_EQ(tp.points.at(fap::fp("8.4")).x, 100);
    const cv::Mat back = cv::imread((dir / "pts_neutral.png").string());
    ASSERT_FALSE(back.empty());
    EXPECT_EQ(back.size(), img.size());
}

// A clone's eye openings end at the photo's corners only when --points-out gives them: without
// them the player's generic slits were narrower than franck's eyes, and an iris turned towards
// a corner went behind skin painted with the photo's eye.
TEST(PointsOut, the_photo_points_add_the_eye_corners_and_the_nose_tip) {
    cv::VideoCapture cap(FAP_SHARED_DATA "/video/franck.webm");
    cv::Mat bgr, gray;
    if (!cap.read(bgr)) {
        GTEST_SKIP() << "no " FAP_SHARED_DATA "/video/franck.webm";
    }
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    const auto boxes = tracker::auto_init(gray);
    ASSERT_TRUE(boxes.has_value());
    const tracker::FaceTracker t(*boxes, gray);
    const fap::FeaturePointSet pts = tracker::app::photo_points(t);
    const fap::FeaturePointSet tracked = t.neutral_points();
    EXPECT_EQ(pts.count(), tracked.count() + 5);
    for (std::size_t c = 0; c < tracker::kNumEyeCorners; ++c) {
        const auto corner = t.neutral().eye_corners[c];
        ASSERT_TRUE(corner.has_value()) << c;
        const fap::Vec3 p = pts.at(tracker::feature_point_of(static_cast<tracker::EyeCorner>(c)));
        EXPECT_FLOAT_EQ(static_cast<float>(p.x), corner->x);
        EXPECT_FLOAT_EQ(static_cast<float>(p.y), corner->y);
    }
    ASSERT_TRUE(t.neutral().nose_tip.has_value());
    EXPECT_FLOAT_EQ(static_cast<float>(pts.at(fap::fp("9.3")).y), t.neutral().nose_tip->y);
    // The inner corners lie between the pupils, the outer ones outside them.
    EXPECT_LT(pts.at(fap::fp("3.11")).x, pts.at(fap::fp("3.5")).x);
    EXPECT_GT(pts.at(fap::fp("3.7")).x, pts.at(fap::fp("3.5")).x);
    EXPECT_GT(pts.at(fap::fp("3.8")).x, pts.at(fap::fp("3.6")).x);
    EXPECT_LT(pts.at(fap::fp("3.12")).x, pts.at(fap::fp("3.6")).x);
}

// ---------------------------------------------------------------------------------------------
// Video sources
// ---------------------------------------------------------------------------------------------

TEST(VideoSource, missing_file_names_it) {
    try {
        (void)tracker::app::open_video_source("/nonexistent/x.mp4");
        ADD_FAILURE() << "no error";
    } catch (const fap::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("cannot open video '/nonexistent/x.mp4'"),
                  std::string::npos)
                << e.what();
    }
}

TEST(VideoSource, non_video_file_and_bad_camera_are_errors) {
    TempDir dir;
    std::ofstream(dir / "fake.mp4") << "not a video";
    EXPECT_THROW((void)tracker::app::open_video_source((dir / "fake.mp4").string()),
                 fap::InputError);
    EXPECT_THROW((void)tracker::app::open_video_source("camera:abc"), fap::InputError);
    EXPECT_THROW((void)tracker::app::open_video_source(dir.path().string()), fap::InputError);
}

TEST(VideoSource, image_folder_is_read_in_name_order) {
    TempDir dir;
    for (int i : {2, 0, 1}) {
        cv::imwrite((dir / ("f" + std::to_string(i) + ".png")).string(),
                    cv::Mat(20, 30, CV_8UC3, cv::Scalar(i * 50, 0, 0)));
    }
    std::ofstream(dir / "notes.txt") << "ignored";
    auto src = tracker::app::open_video_source(dir.path().string());
    EXPECT_EQ(src->frame_count(), 3);
    cv::Mat f;
    for (int i = 0; i < 3; ++i) {
        ASSERT_TRUE(src->read(f));
        EXPECT_EQ(f.at<cv::Vec3b>(0, 0)[0], i * 50);
    }
    EXPECT_FALSE(src->read(f));
}

TEST(VideoSource, video_file_reads_every_frame) {
    TempDir dir;
    const fs::path v = write_synthetic_video(dir.path(), 6);
    auto src = tracker::app::open_video_source(v.string());
    cv::Mat f;
    int n = 0;
    while (src->read(f)) {
        EXPECT_EQ(f.size(), cv::Size(240, 200));
        ++n;
    }
    EXPECT_EQ(n, 6);
    EXPECT_NEAR(src->fps(), 25, 0.01);
}

// ---------------------------------------------------------------------------------------------
// The built tracker_node binary
// ---------------------------------------------------------------------------------------------
