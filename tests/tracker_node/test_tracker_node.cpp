// SPDX-License-Identifier: MIT
// tracker_node: option parsing, output adapters, and runs of the built binary and eval tools.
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
#include "track_csv.hpp"
#include "tracker_app/tracker_options.hpp"
#include "video_source.hpp"
#include "tracker/init_boxes.hpp"
#include "temp_folder.hpp"

namespace fs = std::filesystem;
using tracker::app::parse_tracker_options;
using tracker::app::TrackerNodeOptions;

namespace {

TrackerNodeOptions parse(std::vector<std::string> args) {
    args.insert(args.begin(), "tracker_node");
    std::vector<const char*> argv;
    for (const auto& a : args) {
        argv.push_back(a.c_str());
    }
    return parse_tracker_options(static_cast<int>(argv.size()), argv.data());
}

// The UsageError message for `args`; fails the test when parsing succeeds.
std::string usage_error(const std::vector<std::string>& args) {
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

std::string quote(const std::string& s) {
    std::string q = "'";
    for (const char c : s) {
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    }
    return q + "'";
}

ProcessResult run(const std::string& exe, const std::vector<std::string>& args) {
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

std::vector<std::string> read_lines(const fs::path& p) {
    std::ifstream in(p);
    std::vector<std::string> lines;
    std::string l;
    while (std::getline(in, l)) {
        lines.push_back(l);
    }
    return lines;
}

nlohmann::json read_json(const fs::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
}

// Files in `dir` whose name contains ".partial": left-overs of an interrupted output.
std::vector<std::string> partial_files(const fs::path& dir) {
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
cv::Mat synthetic_face(int dx, int dy, int open) {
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
tracker::InitBoxes synthetic_boxes() {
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
fs::path write_synthetic_video(const fs::path& dir, int n) {
    const fs::path path = dir / "face.avi";
    cv::VideoWriter w(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                      25, {240, 200});
    EXPECT_TRUE(w.isOpened());
    for (int i = 0; i < n; ++i) {
        w.write(synthetic_face(i % 3 - 1, (i / 3) % 2, (i % 5 == 4) ? 6 : 0));
    }
    return path;
}

const char* const kCsvHeader =
        "frame,state,confidence,fp3_5_x,fp3_5_y,fp3_6_x,fp3_6_y,fp3_1_x,fp3_1_y,fp3_2_x,fp3_2_y,"
        "fp3_3_x,fp3_3_y,fp3_4_x,fp3_4_y,fp4_1_x,fp4_1_y,fp4_2_x,fp4_2_y,fp4_3_x,fp4_3_y,"
        "fp4_4_x,fp4_4_y,fp4_5_x,fp4_5_y,fp4_6_x,fp4_6_y,fp8_1_x,fp8_1_y,fp8_2_x,fp8_2_y,"
        "fp8_3_x,fp8_3_y,fp8_4_x,fp8_4_y,fp2_2_x,fp2_2_y,fp2_3_x,fp2_3_y,fp9_15_x,fp9_15_y,"
        "yaw,pitch,roll,pose,pose_hidden,pose_rms_px";

}  // namespace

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
    EXPECT_FALSE(o.help.has_value());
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
          "--wire",       "--intra-period", "--fap-quant", "--loop"}) {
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
    EXPECT_EQ(row.substr(row.size() - 20), ",1.00,2.00,,,,none,,") << row;
    EXPECT_EQ(std::count(row.begin(), row.end(), ','), 46);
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
    const std::string row = tracker::app::track_csv_row(3, r);
    EXPECT_EQ(row.substr(row.size() - 35), ",-32.50,10.00,-4.00,held,right,0.75") << row;
    EXPECT_EQ(std::count(row.begin(), row.end(), ','), 46);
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

TEST(TrackerNodeBinary, synthetic_video_gives_fap_csv_overlay_and_stats) {
    TempDir dir;
    const int n = 12;
    const fs::path video = write_synthetic_video(dir.path(), n);
    tracker::save_init_boxes(dir / "boxes.json", synthetic_boxes(), {240, 200});
    const auto r =
            run(TRACKER_NODE_PATH,
                {"--input", video.string(), "--init", (dir / "boxes.json").string(), "--fap-out",
                 (dir / "t.fap").string(), "--track-out", (dir / "t.csv").string(), "--overlay",
                 (dir / "o.avi").string(), "--stats-json", (dir / "s.json").string(),
                 "--points-out", (dir / "p.json").string(), "--init-out",
                 (dir / "b2.json").string(), "--log-level", "warn"});
    ASSERT_EQ(r.code, 0) << r.output;
    const fap::FapAnimation anim = fap::read_fap_file(dir / "t.fap");
    EXPECT_EQ(anim.frames.size(), static_cast<std::size_t>(n));
    EXPECT_DOUBLE_EQ(anim.fps, 25);
    EXPECT_GT(anim.frames.front().count(), 0);
    const auto lines = read_lines(dir / "t.csv");
    ASSERT_EQ(lines.size(), static_cast<std::size_t>(n + 1));
    EXPECT_EQ(lines[0], kCsvHeader);
    EXPECT_EQ(lines[1].rfind("0,", 0), 0u);
    EXPECT_EQ(lines[n].rfind(std::to_string(n - 1) + ",", 0), 0u);
    const auto stats = read_json(dir / "s.json");
    EXPECT_EQ(stats["frames"], n);
    EXPECT_GT(stats["fps_tracking"].get<double>(), 0);
    EXPECT_GT(stats["fps_end_to_end"].get<double>(), 0);
    EXPECT_TRUE(stats.contains("frames_lost"));
    cv::VideoCapture cap((dir / "o.avi").string());
    int frames = 0;
    cv::Mat f;
    while (cap.read(f)) {
        ++frames;
    }
    EXPECT_EQ(frames, n);
    EXPECT_EQ(read_json(dir / "p.json")["width"], 240);
    EXPECT_TRUE(fs::exists(dir / "p_neutral.png"));
    EXPECT_NO_THROW((void)tracker::load_init_boxes(dir / "b2.json"));
    EXPECT_TRUE(partial_files(dir.path()).empty());
}

TEST(TrackerNodeBinary, start_and_max_frames_limit_the_run) {
    TempDir dir;
    const fs::path video = write_synthetic_video(dir.path(), 10);
    tracker::save_init_boxes(dir / "boxes.json", synthetic_boxes(), {240, 200});
    const auto r = run(TRACKER_NODE_PATH,
                       {"--input", video.string(), "--init", (dir / "boxes.json").string(),
                        "--track-out", (dir / "t.csv").string(), "--start-frame", "3",
                        "--max-frames", "4", "--log-level", "error"});
    ASSERT_EQ(r.code, 0) << r.output;
    const auto lines = read_lines(dir / "t.csv");
    ASSERT_EQ(lines.size(), 5u);
    // The frame column counts input frames, so it lines up with ground truth.
    EXPECT_EQ(lines[1].rfind("3,", 0), 0u) << lines[1];
    EXPECT_EQ(lines[4].rfind("6,", 0), 0u) << lines[4];
}

TEST(TrackerNodeBinary, bad_input_fails_and_leaves_no_output) {
    TempDir dir;
    const auto r = run(TRACKER_NODE_PATH,
                       {"--input", (dir / "missing.webm").string(), "--auto-init", "--fap-out",
                        (dir / "t.fap").string(), "--track-out", (dir / "t.csv").string()});
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find("tracker_node: error: cannot open video"), std::string::npos)
            << r.output;
    EXPECT_FALSE(fs::exists(dir / "t.fap"));
    EXPECT_FALSE(fs::exists(dir / "t.csv"));
    EXPECT_TRUE(partial_files(dir.path()).empty());
}

TEST(TrackerNodeBinary, bad_init_file_fails_and_leaves_no_output) {
    TempDir dir;
    const fs::path video = write_synthetic_video(dir.path(), 3);
    std::ofstream(dir / "boxes.json") << "{\"version\": 1, \"mouth\": [1, 2]}";
    const auto r = run(TRACKER_NODE_PATH,
                       {"--input", video.string(), "--init", (dir / "boxes.json").string(),
                        "--fap-out", (dir / "t.fap").string()});
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find("boxes.json"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "t.fap"));
}

TEST(TrackerNodeBinary, bad_output_name_fails_before_writing_anything) {
    TempDir dir;
    const fs::path video = write_synthetic_video(dir.path(), 3);
    tracker::save_init_boxes(dir / "boxes.json", synthetic_boxes(), {240, 200});
    fs::create_directory(dir / "folder");  // a file output named like a folder
    for (const std::vector<std::string>& bad :
         {std::vector<std::string>{"--overlay", (dir / "o.xyz").string()},
          std::vector<std::string>{"--fap-out", (dir / "nodir" / "t.fap").string()},
          std::vector<std::string>{"--fap-out", (dir / "folder").string()}}) {
        std::vector<std::string> args{"--input",      video.string(),
                                      "--init",       (dir / "boxes.json").string(),
                                      "--points-out", (dir / "p.json").string(),
                                      "--init-out",   (dir / "b2.json").string(),
                                      "--track-out",  (dir / "t.csv").string()};
        args.insert(args.end(), bad.begin(), bad.end());
        const auto r = run(TRACKER_NODE_PATH, args);
        // An extension the writer does not know is a usage error (it once exited 1).
        EXPECT_EQ(r.code, bad[0] == "--overlay" ? 2 : 1) << r.output;
        EXPECT_NE(r.output.find(bad[1]), std::string::npos) << r.output;
        for (const char* f : {"p.json", "p_neutral.png", "b2.json", "t.csv"}) {
            EXPECT_FALSE(fs::exists(dir / f)) << bad[0] << " left " << f;
        }
        EXPECT_TRUE(partial_files(dir.path()).empty());
    }
}

namespace {

bool is_char_device(const fs::path& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

std::string file_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

// The user's boxes are an input: an output on them, under any name, is refused before any work
// and they stay as they were.
TEST(TrackerNodeBinary, an_output_on_the_init_boxes_leaves_them_as_they_were) {
    TempDir dir;
    const fs::path video = write_synthetic_video(dir.path(), 3);
    tracker::save_init_boxes(dir / "boxes.json", synthetic_boxes(), {240, 200});
    const std::string before = file_text(dir / "boxes.json");
    fs::create_hard_link(dir / "boxes.json", dir / "hard.json");
    fs::create_symlink("boxes.json", dir / "soft.json");
    for (const char* flag : {"--track-out", "--stats-json", "--points-out", "--init-out"}) {
        for (const char* name : {"hard.json", "soft.json", "boxes.json"}) {
            const auto r = run(TRACKER_NODE_PATH,
                               {"--input", video.string(), "--init", (dir / "boxes.json").string(),
                                flag, (dir / name).string()});
            EXPECT_EQ(r.code, 2) << flag << " " << name << ": " << r.output;
            EXPECT_NE(r.output.find(std::string(flag) + " '" + (dir / name).string() +
                                    "' is the --init"),
                      std::string::npos)
                    << r.output;
            EXPECT_EQ(file_text(dir / "boxes.json"), before) << flag << " " << name;
        }
    }
    EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir / "soft.json")));
    EXPECT_TRUE(partial_files(dir.path()).empty());
}

// Outputs named like an existing folder fail before the first frame is tracked, saying so: the
// overlay video and the neutral image --points-out writes beside its JSON (they used to fail at
// the rename, after the whole run).
TEST(TrackerNodeBinary, outputs_named_like_a_folder_fail_before_tracking) {
    TempDir dir;
    const fs::path video = write_synthetic_video(dir.path(), 3);
    tracker::save_init_boxes(dir / "boxes.json", synthetic_boxes(), {240, 200});
    fs::create_directory(dir / "X.mp4");
    fs::create_directory(dir / "p_neutral.png");
    for (const auto& [flag, value, named] :
         {std::tuple{"--overlay", dir / "X.mp4", dir / "X.mp4"},
          std::tuple{"--points-out", dir / "p.json", dir / "p_neutral.png"}}) {
        const auto r = run(TRACKER_NODE_PATH,
                           {"--input", video.string(), "--init", (dir / "boxes.json").string(),
                            "--track-out", (dir / "t.csv").string(), flag, value.string()});
        EXPECT_EQ(r.code, 1) << r.output;
        EXPECT_EQ(r.output, "tracker_node: error: cannot write '" + named.string() +
                                    "': it is a directory; expected a file name\n");
        EXPECT_FALSE(fs::exists(dir / "t.csv"));
        EXPECT_FALSE(fs::exists(dir / "p.json"));
        EXPECT_TRUE(partial_files(dir.path()).empty());
    }
}

// Outputs into a character device (through a link to /dev/null, so that a writer renaming over
// it would replace the link, not the device) or a FIFO are written through, never replaced.
TEST(TrackerNodeBinary, outputs_into_a_device_or_a_fifo_are_written_through) {
    TempDir dir;
    const int n = 4;
    const fs::path video = write_synthetic_video(dir.path(), n);
    tracker::save_init_boxes(dir / "boxes.json", synthetic_boxes(), {240, 200});
    ASSERT_EQ(::mkfifo((dir / "faps").c_str(), 0600), 0);
    std::vector<std::string> args{"--input",   video.string(),
                                  "--init",    (dir / "boxes.json").string(),
                                  "--fap-out", (dir / "faps").string()};
    const bool have_null = is_char_device("/dev/null");
    if (have_null) {
        fs::create_symlink("/dev/null", dir / "null");
        args.insert(args.end(), {"--stats-json", (dir / "null").string(), "--track-out",
                                 (dir / "null").string()});
    }
    std::string cmd = "cat " + quote((dir / "faps").string()) + " > " +
                      quote((dir / "got.fap").string()) + " & " + quote(TRACKER_NODE_PATH);
    for (const auto& a : args) {
        cmd += " " + quote(a);
    }
    const auto r = run("/bin/sh", {"-c", cmd + "; s=$?; wait; exit $s"});
    EXPECT_EQ(r.code, 0) << r.output;
    struct stat st {};
    ASSERT_EQ(::lstat((dir / "faps").c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the FIFO was replaced";
    EXPECT_EQ(fap::read_fap_file(dir / "got.fap").frames.size(), static_cast<std::size_t>(n));
    if (have_null) {
        EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir / "null")));
        EXPECT_TRUE(is_char_device("/dev/null"));
    }
    EXPECT_TRUE(partial_files(dir.path()).empty());
}

TEST(TrackerNodeBinary, usage_errors_exit_2) {
    const auto r = run(TRACKER_NODE_PATH, {"--input", "x.webm", "--max-frames", "lots"});
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("tracker_node: error:"), std::string::npos);
    EXPECT_NE(r.output.find("--max-frames"), std::string::npos);
    const auto h = run(TRACKER_NODE_PATH, {"--help"});
    EXPECT_EQ(h.code, 0);
    EXPECT_NE(h.output.find("--auto-init"), std::string::npos);
}

// Frames in a .fap text: its value lines (every other non-comment line after the header).
std::size_t fap_frames_in(const fs::path& p) {
    std::size_t lines = 0;
    for (const auto& l : read_lines(p)) {
        if (!l.empty() && l[0] != '#') {
            ++lines;
        }
    }
    return lines > 0 ? (lines - 1) / 2 : 0;
}

// Kill -9 of a live recording keeps every frame it had written: the partial
// beside the target holds them and `fap_tool recover` makes it a valid .fap, frame for frame the
// same as an uninterrupted run over the same frames.
TEST(TrackerNodeBinary, kill_9_mid_recording_keeps_every_frame_written) {
    TempDir dir;
    const fs::path video = write_synthetic_video(dir.path(), 150);  // 6 s at 25 fps
    tracker::save_init_boxes(dir / "boxes.json", synthetic_boxes(), {240, 200});
    const std::string exe = TRACKER_NODE_PATH;
    const std::string boxes = (dir / "boxes.json").string();
    const std::string rec = (dir / "rec.fap").string();
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        ::execl(exe.c_str(), exe.c_str(), "--input", video.c_str(), "--init", boxes.c_str(),
                "--realtime", "--fap-out", rec.c_str(), "--log-level", "error",
                static_cast<char*>(nullptr));
        ::_exit(127);
    }
    // Wait until the partial holds at least one second (25 frames), then kill -9 at once.
    fs::path partial;
    std::size_t seen = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (seen < 25 && std::chrono::steady_clock::now() < deadline) {
        const auto p = partial_files(dir.path());
        if (!p.empty()) {
            partial = p.front();
            seen = fap_frames_in(partial);
        }
        ::usleep(5000);
    }
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the tracker ended before it was killed";
    ASSERT_GE(seen, 25U) << "the partial never held a second of frames";
    EXPECT_FALSE(fs::exists(rec));  // nothing complete was claimed
    ASSERT_EQ(fs::path(partial).parent_path(), dir.path());

    const auto info = run(FAP_TOOL_PATH, {"info", partial.string()});
    EXPECT_NE(info.code, 0) << "the partial must not pass for a complete file: " << info.output;
    const auto r = run(FAP_TOOL_PATH, {"recover", partial.string(), rec});
    ASSERT_EQ(r.code, 0) << r.output;
    const fap::FapAnimation back = fap::read_fap_file(rec);
    EXPECT_GE(back.frames.size(), seen);  // every frame seen before the kill is kept
    EXPECT_EQ(back.fps, 25.0);
    std::cout << "kill -9 after " << seen << " frames on disk: recovered " << back.frames.size()
              << " frames\n";

    // The same frames as a run that was not interrupted.
    const auto full = run(TRACKER_NODE_PATH, {"--input", video.string(), "--init", boxes,
                                              "--max-frames", std::to_string(back.frames.size()),
                                              "--fap-out", (dir / "full.fap").string()});
    ASSERT_EQ(full.code, 0) << full.output;
    const fap::FapAnimation want = fap::read_fap_file(dir / "full.fap");
    ASSERT_EQ(want.frames.size(), back.frames.size());
    for (std::size_t i = 0; i < want.frames.size(); ++i) {
        EXPECT_EQ(back.frames[i].values, want.frames[i].values) << "frame " << i;
        EXPECT_EQ(back.frames[i].mask, want.frames[i].mask) << "frame " << i;
    }
}

// Runs `exe` with every file it writes limited in size (RLIMIT_FSIZE, 16 blocks: 8 KiB in dash,
// 16 KiB in bash): a write past it fails with EFBIG as one on a full disk fails with ENOSPC;
// SIGXFSZ is ignored so that the write returns the error.
ProcessResult run_on_a_full_disk(const std::string& exe, const std::vector<std::string>& args) {
    std::vector<std::string> sh{"-c", "trap '' XFSZ; ulimit -f 16; exec \"$@\"", "sh", exe};
    sh.insert(sh.end(), args.begin(), args.end());
    return run("/bin/sh", sh);
}

// Every streamed writer on a full disk fails with a one-line error
// naming its file, exit 1, and leaves nothing under any final name (earlier outputs included)
// and no temporary.
TEST(TrackerNodeBinary, full_disk_fails_every_writer_and_leaves_nothing) {
    TempDir dir;
    const fs::path video = write_synthetic_video(dir.path(), 60);
    tracker::save_init_boxes(dir / "boxes.json", synthetic_boxes(), {240, 200});
    for (const char* out :
         {"--fap-out=t.fap", "--overlay=o.avi", "--overlay=o.mp4", "--track-out=t.csv"}) {
        const std::string flag(out);
        const std::string name = flag.substr(flag.find('=') + 1);
        const auto r = run_on_a_full_disk(
                TRACKER_NODE_PATH,
                {"--input", video.string(), "--init", (dir / "boxes.json").string(),
                 flag.substr(0, flag.find('=')), (dir / name).string(), "--init-out",
                 (dir / "b.json").string(), "--stats-json", (dir / "s.json").string()});
        EXPECT_EQ(r.code, 1) << out << ": " << r.output;
        EXPECT_NE(r.output.find("tracker_node: error: cannot write"), std::string::npos)
                << r.output;
        EXPECT_NE(r.output.find(name), std::string::npos) << r.output;
        for (const char* f : {"t.fap", "o.avi", "o.mp4", "t.csv", "b.json", "s.json"}) {
            EXPECT_FALSE(fs::exists(dir / f)) << out << " left " << f;
        }
        EXPECT_TRUE(partial_files(dir.path()).empty()) << out;
    }
}

// A Latin-1 input name still gives valid JSON stats, and a file
// that is not a video gives one line, with no FFmpeg/GStreamer chatter before it.
TEST(TrackerNodeBinary, latin1_names_give_valid_json_and_bad_video_one_line) {
    TempDir dir;
    const fs::path video = write_synthetic_video(dir.path(), 4);
    const fs::path latin1 = dir / "caf\xe9.avi";
    fs::rename(video, latin1);
    tracker::save_init_boxes(dir / "boxes.json", synthetic_boxes(), {240, 200});
    const auto r = run(TRACKER_NODE_PATH,
                       {"--input", latin1.string(), "--init", (dir / "boxes.json").string(),
                        "--stats-json", (dir / "s.json").string(), "--log-level", "error"});
    ASSERT_EQ(r.code, 0) << r.output;
    const nlohmann::json j = read_json(dir / "s.json");
    EXPECT_EQ(j["frames"], 4);
    EXPECT_NE(j["input"].get<std::string>().find("caf\xef\xbf\xbd.avi"), std::string::npos);

    std::ofstream(dir / "bad.mp4") << "not a video";
    const auto bad = run(TRACKER_NODE_PATH, {"--input", (dir / "bad.mp4").string(), "--auto-init",
                                             "--fap-out", (dir / "t.fap").string()});
    EXPECT_EQ(bad.code, 1);
    EXPECT_EQ(bad.output, "tracker_node: error: cannot open video '" + (dir / "bad.mp4").string() +
                                  "': not a video OpenCV can decode (mp4, webm, avi, ...)\n");
}

// A black video with valid init boxes is not "tracked" (it was: 100 frames,
// 0 lost, points above the image); the error names the frame, the file and the box.
TEST(TrackerNodeBinary, a_black_video_is_refused_not_tracked) {
    TempDir dir;
    const fs::path video = dir / "black.avi";
    {
        cv::VideoWriter w(video.string(), cv::CAP_FFMPEG,
                          cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, {240, 200});
        for (int i = 0; i < 10; ++i) {
            w.write(cv::Mat(200, 240, CV_8UC3, cv::Scalar(0, 0, 0)));
        }
    }
    tracker::save_init_boxes(dir / "boxes.json", synthetic_boxes(), {240, 200});
    const auto r = run(TRACKER_NODE_PATH,
                       {"--input", video.string(), "--init", (dir / "boxes.json").string(),
                        "--fap-out", (dir / "t.fap").string(), "--log-level", "error"});
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find("frame 0 of '" + video.string() + "' is flat in the left_pupil box"),
              std::string::npos)
            << r.output;
    EXPECT_FALSE(fs::exists(dir / "t.fap"));
    EXPECT_TRUE(partial_files(dir.path()).empty());
}

// An odd-sized input is not cropped to even in the overlay video (H.264
// needs even sizes): the overlay gets a black column and row, and keeps every input pixel.
TEST(TrackerNodeBinary, an_odd_sized_input_keeps_every_pixel_in_the_overlay) {
    TempDir dir;
    const fs::path video = dir / "odd";  // a folder of PNGs: a video codec would crop it
    fs::create_directory(video);
    for (int i = 0; i < 6; ++i) {
        cv::Mat f;
        cv::copyMakeBorder(synthetic_face(0, 0, 0), f, 0, 1, 0, 1, cv::BORDER_REPLICATE);
        cv::imwrite((video / ("f" + std::to_string(i) + ".png")).string(), f);
    }
    tracker::save_init_boxes(dir / "boxes.json", synthetic_boxes(), {241, 201});
    const auto r = run(TRACKER_NODE_PATH,
                       {"--input", video.string(), "--init", (dir / "boxes.json").string(),
                        "--overlay", (dir / "o.mp4").string(), "--log-level", "error"});
    ASSERT_EQ(r.code, 0) << r.output;
    cv::VideoCapture cap((dir / "o.mp4").string());
    cv::Mat f;
    ASSERT_TRUE(cap.read(f));
    EXPECT_EQ(f.cols, 242);
    EXPECT_EQ(f.rows, 202);
}

// The frames one run of tracker_node --publish sent (on `wire`), decoded, and its description.
struct Published {
    std::vector<fap::FapFrame> frames;
    std::vector<fap::transport::FaceDescription> descriptions;
    nlohmann::json stats;
};

Published publish_synthetic_video(const TempDir& dir, int n, const std::string& wire) {
    const fs::path video = write_synthetic_video(dir.path(), n);
    tracker::save_init_boxes(dir / "boxes.json", synthetic_boxes(), {240, 200});
    const std::string face = "tn_test_" + std::to_string(::getpid()) + wire;
    // Built-in loopback-only config (no CYCLONEDDS_URI in tests); a domain of its own.
    const std::uint32_t domain = fap::testing::test_domain();
    fap::transport::Participant participant(domain);
    fap::transport::ReaderOptions ro;
    ro.face_id = face;
    fap::transport::FapReader raw(participant, ro);
    fap::transport::CodedReader coded(participant, ro);
    fap::transport::FaceDescriptionReader descriptions(participant, ro);
    const auto r =
            run(TRACKER_NODE_PATH,
                {"--input", video.string(), "--init", (dir / "boxes.json").string(), "--publish",
                 "--wire", wire, "--domain", std::to_string(domain), "--face-id", face,
                 "--wait-readers", "1", "--fap-out", (dir / "t.fap").string(), "--stats-json",
                 (dir / "s.json").string(), "--log-level", "warn"});
    EXPECT_EQ(r.code, 0) << r.output;
    Published got;
    fap::CodedStreamReceiver decoder;
    for (int i = 0; i < 50 && got.frames.size() < static_cast<std::size_t>(n); ++i) {
        (void)raw.wait_for(std::chrono::milliseconds(50));
        (void)coded.wait_for(std::chrono::milliseconds(50));
        for (auto& s : raw.take()) {
            got.frames.push_back(s.frame);
        }
        for (auto& s : coded.take()) {
            if (auto f = decoder.receive(s.sequence, s.payload)) {
                got.frames.push_back(*f);
            }
        }
    }
    for (int i = 0; i < 20 && got.descriptions.empty(); ++i) {
        (void)descriptions.wait_for(std::chrono::milliseconds(100));
        got.descriptions = descriptions.take();
    }
    std::ifstream in(dir / "s.json");
    got.stats = nlohmann::json::parse(in);
    return got;
}

TEST(TrackerNodeBinary, publish_sends_description_and_every_frame_coded_by_default) {
    for (const std::string wire : {"coded", "raw"}) {
        TempDir dir;
        const int n = 8;
        const Published got = publish_synthetic_video(dir, n, wire);
        ASSERT_EQ(got.frames.size(), static_cast<std::size_t>(n)) << wire;
        const fap::FapAnimation file = fap::read_fap_file(dir / "t.fap");
        for (int i = 0; i < n; ++i) {
            const fap::FapFrame& f = got.frames[static_cast<std::size_t>(i)];
            const fap::FapFrame& want = file.frames[static_cast<std::size_t>(i)];
            EXPECT_EQ(f.frame_number, static_cast<std::uint32_t>(i));
            // What goes over DDS is what goes into the file: exactly on the raw wire, within half
            // a quantiser step (fap_quant 1) on the coded one.
            EXPECT_EQ(f.mask, want.mask) << wire << " frame " << i;
            for (int fap = 3; fap <= fap::kNumFaps; ++fap) {
                const int tolerance = wire == "raw" ? 0 : fap::fap_step(fap, 1) / 2;
                EXPECT_LE(std::abs(f.value(fap) - want.value(fap)), tolerance)
                        << wire << " frame " << i << " FAP " << fap;
            }
            // Each frame carries its source time (when it was read, on the shared clock).
            EXPECT_TRUE(fap::ms_since_source(f.timestamp_ns).has_value()) << f.timestamp_ns;
        }
        ASSERT_EQ(got.descriptions.size(), 1u);
        EXPECT_DOUBLE_EQ(got.descriptions[0].fps, 25);
        EXPECT_GT(got.descriptions[0].fapu.es0, 0);
        EXPECT_TRUE(got.descriptions[0].neutral.has(fap::fp("3.5")));
        EXPECT_EQ(got.stats.at("wire"), wire);
        EXPECT_EQ(got.stats.at("publish_latency_ms").at("count"), n);
        EXPECT_GE(got.stats.at("publish_latency_ms").at("max").get<double>(),
                  got.stats.at("publish_latency_ms").at("median").get<double>());
        EXPECT_EQ(got.stats.contains("coded_packets"), wire == "coded");
        if (wire == "coded") {
            EXPECT_EQ(got.stats.at("coded_packets"), n);
            EXPECT_GE(got.stats.at("forced_intra_packets").get<int>(), 1);
            EXPECT_LT(got.stats.at("coded_payload_bytes_per_frame").get<double>(), 40.0);
        }
    }
}

// Two trackers publishing one --face-id used to merge into one stream without a word.
// Each of them now warns once naming the face and says so in its stats; trackers with faces of
// their own (on the same domain, at the same time) do not.
TEST(TrackerNodeBinary, two_trackers_with_one_face_id_both_warn_and_two_ids_do_not) {
    TempDir dir;
    const fs::path video = write_synthetic_video(dir.path(), 100);  // 4 s with --realtime
    tracker::save_init_boxes(dir / "boxes.json", synthetic_boxes(), {240, 200});
    const std::string domain = fap::testing::test_domain_arg();
    const std::string tag = std::to_string(::getpid());
    const std::vector<std::string> faces{"twin-" + tag, "twin-" + tag, "solo-a-" + tag,
                                         "solo-b-" + tag};
    std::vector<ProcessResult> results(faces.size());
    std::vector<std::thread> trackers;
    for (std::size_t i = 0; i < faces.size(); ++i) {
        trackers.emplace_back([&, i] {
            results[i] = run(TRACKER_NODE_PATH,
                             {"--input", video.string(), "--init", (dir / "boxes.json").string(),
                              "--realtime", "--publish", "--domain", domain, "--face-id", faces[i],
                              "--stats-json", (dir / (std::to_string(i) + ".json")).string(),
                              "--log-level", "warn"});
        });
    }
    for (auto& t : trackers) {
        t.join();
    }
    for (std::size_t i = 0; i < faces.size(); ++i) {
        const auto& r = results[i];
        ASSERT_EQ(r.code, 0) << r.output;
        const std::string warning = "another publisher is sending face '" + faces[i] + "' too";
        const bool shared = i < 2;
        EXPECT_EQ(r.output.find(warning) != std::string::npos, shared) << faces[i] << r.output;
        EXPECT_EQ(r.output.find("another publisher"), r.output.rfind("another publisher"))
                << "warned more than once: " << r.output;
        EXPECT_EQ(read_json(dir / (std::to_string(i) + ".json")).at("face_id_shared"), shared);
    }
}

// ---------------------------------------------------------------------------------------------
// eval_tracking and compare_fap on data with known answers
// ---------------------------------------------------------------------------------------------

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
        csv << ",,,,none,,\n";  // no head pose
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

TEST(TrackerNodeBinary, a_replay_refuses_a_frame_rate_it_cannot_keep) {
    TempDir dir;
    std::ofstream(dir / "slow.fap") << "2.1 test 1e-300 1\n"
                                    << std::string(68 * 2 - 1, '0') << "\n0\n";
    const fs::path f = dir / "slow.fap";
    // (The built-in loopback-only config.)
    const auto r = run(TRACKER_NODE_PATH, {"--input", f.string(), "--publish", "--domain", "57"});
    EXPECT_EQ(r.code, 1) << r.output;
    // The reader names the file and the value; no "requirement failed" with the build's path.
    EXPECT_EQ(r.output, "tracker_node: error: " + f.string() +
                                ":1: expected a frame rate in [0.1, 10000] as the header's fps "
                                "field, found '1e-300'\n");
}

// ---------------------------------------------------------------------------------------------
// Real data (skipped without /work/shared/data)
// ---------------------------------------------------------------------------------------------

TEST(TrackerNodeReal, franck_first_100_frames_follow_the_gt) {
    const fs::path video = fs::path(FAP_SHARED_DATA) / "video" / "franck.webm";
    const fs::path gt = fs::path(FAP_SHARED_DATA) / "talking_face_gt" / "franck_gt68_webm360.txt";
    if (!fs::exists(video) || !fs::exists(gt)) {
        GTEST_SKIP() << "no " << video;
    }
    TempDir dir;
    const auto r =
            run(TRACKER_NODE_PATH, {"--input", video.string(), "--auto-init", "--max-frames", "100",
                                    "--fap-out", (dir / "t.fap").string(), "--track-out",
                                    (dir / "t.csv").string(), "--log-level", "warn"});
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(fap::read_fap_file(dir / "t.fap").frames.size(), 100u);
    EXPECT_EQ(read_lines(dir / "t.csv").size(), 101u);
    const auto e =
            run(EVAL_TRACKING_PATH, {"--track", (dir / "t.csv").string(), "--gt", gt.string(),
                                     "--frames", "0-99", "--json", (dir / "e.json").string()});
    ASSERT_EQ(e.code, 0) << e.output;
    const auto j = read_json(dir / "e.json");
    // Loose bounds: they catch a tracker that lost the face or swapped left and right, not
    // accuracy regressions (docs/tracker-node.md has the full-clip figures).
    EXPECT_LT(j["groups"]["pupils"]["median_iod_pct"].get<double>(), 15) << e.output;
    EXPECT_GT(j["groups"]["pupils"]["coverage"].get<double>(), 0.8) << e.output;
    EXPECT_LT(j["groups"]["lip_corners"]["median_iod_pct"].get<double>(), 35) << e.output;
}

namespace {

// The first `n` frames of franck.webm as PNGs in `dir` (created), each flipped by cv::flip
// with `flip_code` (2: not flipped) and resized to `resize` when given.
bool franck_frames(const fs::path& dir, int n, int flip_code, cv::Size resize = {}) {
    cv::VideoCapture cap((fs::path(FAP_SHARED_DATA) / "video" / "franck.webm").string());
    fs::create_directories(dir);
    cv::Mat f;
    for (int i = 0; i < n; ++i) {
        if (!cap.read(f)) {
            return false;
        }
        if (flip_code != 2) {
            cv::flip(f, f, flip_code);
        }
        if (!resize.empty()) {
            cv::resize(f, f, resize);
        }
        char name[32];
        std::snprintf(name, sizeof name, "frame_%05d.png", i);
        cv::imwrite((dir / name).string(), f);
    }
    return true;
}

}  // namespace

// The upright clip's boxes on an upside-down (or flipped) copy: the pupil boxes hold hair and
// skin, not pupils, and the tracker would "track" them with full confidence. The data check
// refuses them, naming the box; on the upright clip the same boxes still track.
TEST(TrackerNodeReal, upright_boxes_on_an_upside_down_copy_are_refused) {
    if (!fs::exists(fs::path(FAP_SHARED_DATA) / "video" / "franck.webm")) {
        GTEST_SKIP() << "no franck.webm in " << FAP_SHARED_DATA;
    }
    TempDir dir;
    ASSERT_TRUE(franck_frames(dir / "upright", 10, 2));
    const fs::path boxes = dir / "boxes.json";
    const auto made = run(TRACKER_NODE_PATH, {"--input", (dir / "upright").string(), "--auto-init",
                                              "--init-out", boxes.string(), "--max-frames", "1"});
    ASSERT_EQ(made.code, 0) << made.output;
    const auto upright =
            run(TRACKER_NODE_PATH, {"--input", (dir / "upright").string(), "--init", boxes.string(),
                                    "--stats-json", (dir / "upright.json").string()});
    EXPECT_EQ(upright.code, 0) << upright.output;
    for (const int code : {-1, 0}) {  // rotated 180 degrees; upside down (mirrored vertically)
        const fs::path video = dir / ("flipped" + std::to_string(code));
        ASSERT_TRUE(franck_frames(video, 10, code));
        const auto r = run(TRACKER_NODE_PATH, {"--input", video.string(), "--init", boxes.string(),
                                               "--stats-json", (dir / "s.json").string()});
        EXPECT_EQ(r.code, 1) << code << "\n" << r.output;
        EXPECT_NE(r.output.find("frame 0 of '" + video.string() + "': no dark pupil in the "),
                  std::string::npos)
                << r.output;
        EXPECT_NE(r.output.find("the boxes do not fit this face"), std::string::npos) << r.output;
        EXPECT_FALSE(fs::exists(dir / "s.json"));
    }
}

// Boxes carry the frame size they were made for: on a video of another size they are an
// error naming both sizes (not a silent mis-track, nor a misleading "flat in the box").
TEST(TrackerNodeReal, boxes_made_for_another_frame_size_are_refused) {
    if (!fs::exists(fs::path(FAP_SHARED_DATA) / "video" / "franck.webm")) {
        GTEST_SKIP() << "no franck.webm in " << FAP_SHARED_DATA;
    }
    TempDir dir;
    ASSERT_TRUE(franck_frames(dir / "small", 2, 2));
    const fs::path boxes = dir / "boxes.json";
    const auto made = run(TRACKER_NODE_PATH, {"--input", (dir / "small").string(), "--auto-init",
                                              "--init-out", boxes.string(), "--max-frames", "1"});
    ASSERT_EQ(made.code, 0) << made.output;
    for (const cv::Size size : {cv::Size(720, 576), cv::Size(400, 300)}) {
        const fs::path video = dir / ("big" + std::to_string(size.width));
        ASSERT_TRUE(franck_frames(video, 2, 2, size));
        const auto r = run(TRACKER_NODE_PATH, {"--input", video.string(), "--init", boxes.string(),
                                               "--stats-json", (dir / "s.json").string()});
        EXPECT_EQ(r.code, 1) << r.output;
        EXPECT_NE(r.output.find("--init '" + boxes.string() + "' on '" + video.string() +
                                "': init boxes: made for 360x288 frames (their frame_size), but "
                                "the frame is " +
                                std::to_string(size.width) + "x" + std::to_string(size.height)),
                  std::string::npos)
                << r.output;
    }
}

// A video cut short (a copy that stopped half way) is tracked to its cut and says so: a
// warning naming the frames read and announced, and input_truncated in the stats.
TEST(TrackerNodeReal, a_truncated_video_is_tracked_to_its_cut_with_a_warning) {
    const fs::path clip = fs::path(FAP_SHARED_DATA) / "video" / "franck.webm";
    if (!fs::exists(clip)) {
        GTEST_SKIP() << "no " << clip;
    }
    TempDir dir;
    const fs::path whole = dir / "whole.avi";
    {
        cv::VideoCapture cap(clip.string());
        cv::VideoWriter out;
        cv::Mat f;
        for (int i = 0; i < 60 && cap.read(f); ++i) {
            if (!out.isOpened()) {
                ASSERT_TRUE(out.open(whole.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                                     25, f.size()));
            }
            out.write(f);
        }
    }
    const fs::path cut = dir / "cut.avi";
    {
        std::ifstream in(whole, std::ios::binary);
        const std::string bytes{std::istreambuf_iterator<char>(in), {}};
        std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    }
    for (const bool truncated : {false, true}) {
        const fs::path video = truncated ? cut : whole;
        const fs::path stats = dir / "stats.json";
        const auto r = run(TRACKER_NODE_PATH, {"--input", video.string(), "--auto-init",
                                               "--stats-json", stats.string()});
        ASSERT_EQ(r.code, 0) << r.output;
        const auto j = read_json(stats);
        EXPECT_EQ(j.at("input_truncated").get<bool>(), truncated) << j.dump();
        const bool warned =
                r.output.find("'" + video.string() + "' ended after ") != std::string::npos;
        EXPECT_EQ(warned, truncated) << r.output;
        if (truncated) {
            EXPECT_LT(j.at("frames").get<int>(), 40) << j.dump();
            EXPECT_EQ(j.at("input_frames_announced").get<int>(), 60) << j.dump();
            EXPECT_NE(r.output.find(" of the 60 frames its header announces"), std::string::npos)
                    << r.output;
        } else {
            EXPECT_EQ(j.at("frames").get<int>(), 60) << j.dump();
        }
    }
}
