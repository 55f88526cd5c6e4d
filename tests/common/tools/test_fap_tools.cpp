// SPDX-License-Identifier: MIT
// The demo's media tools: fap_tool plot, side_by_side, and fap::media::VideoFileWriter under them.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "fap/error.hpp"
#include "fap/fap_file.hpp"
#include "fap/media/video_file_writer.hpp"
#include "run_command.hpp"
#include "temp_folder.hpp"

namespace fs = std::filesystem;
using fap::testing::run_command;

namespace {

using DemoTools = fap::testing::TempFolderTest;

// Uniform gray frames, frame i at level levels[i] (MJPG keeps a flat frame within a few levels).
void write_levels(const fs::path& path, const std::vector<int>& levels, cv::Size size = {64, 48}) {
    fap::media::VideoFileWriter w(path, size, 25.0);
    for (const int level : levels) {
        w.write(cv::Mat(size, CV_8UC3, cv::Scalar::all(level)));
    }
    w.commit();
}

std::vector<cv::Mat> read_all(const fs::path& path) {
    cv::VideoCapture cap(path.string(), cv::CAP_FFMPEG);
    std::vector<cv::Mat> frames;
    for (cv::Mat f; cap.read(f);) {
        frames.push_back(f.clone());
    }
    return frames;
}

}  // namespace

TEST_F(DemoTools, video_writer_pads_an_odd_frame_and_appears_only_when_committed) {
    const fs::path out = dir_ / "odd.mp4";
    {
        fap::media::VideoFileWriter w(out, {63, 47}, 25.0);
        for (int i = 0; i < 5; ++i) {
            w.write(cv::Mat(47, 63, CV_8UC3, cv::Scalar::all(128)));
        }
        EXPECT_FALSE(fs::exists(out));
        w.commit();
    }
    const auto frames = read_all(out);
    ASSERT_EQ(frames.size(), 5u);
    EXPECT_EQ(frames[0].size(), cv::Size(64, 48));  // a black column and row, nothing cropped
    {
        fap::media::VideoFileWriter w(dir_ / "dropped.avi", {64, 48}, 25.0);
        w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(0)));
    }  // no commit: nothing left
    EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1)
            << "only odd.mp4: neither dropped.avi nor its temporary";
    try {
        fap::media::VideoFileWriter w(dir_ / "x.gif", {64, 48}, 25.0);
        FAIL() << "a .gif was accepted";
    } catch (const fap::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("x.gif"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("expected .mp4"), std::string::npos) << e.what();
    }
}

// Root writes into a read-only folder anyway: run the command as nobody then (setpriv), so the
// folder refuses it as it refuses a user.
static std::string as_a_user() {
    if (::geteuid() != 0) {
        return "";
    }
    return "setpriv --reuid=65534 --regid=65534 --clear-groups ";
}

TEST_F(DemoTools, every_video_writer_names_a_read_only_folder) {
    if (!as_a_user().empty() && !fs::exists("/usr/bin/setpriv")) {
        GTEST_SKIP() << "running as root without setpriv";
    }
    write_levels(dir_ / "a.avi", {0, 10});
    const fs::path ro = dir_ / "ro";
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                fs::perms::group_exec | fs::perms::others_read |
                                fs::perms::others_exec);
    for (const char* ext : {".mp4", ".mkv", ".mov", ".webm", ".avi"}) {
        SCOPED_TRACE(ext);
        const fs::path out = ro / (std::string("x") + ext);
        const auto r =
                run_command(as_a_user() + SIDE_BY_SIDE_PATH + " " + (dir_ / "a.avi").string() +
                            " " + (dir_ / "a.avi").string() + " --out " + out.string());
        EXPECT_EQ(r.status, 1) << r.output;
        // One line, the folder and the reason; not FFmpeg's "no encoder could be opened".
        EXPECT_EQ(r.output, "side_by_side: error: cannot write '" + out.string() + "': folder '" +
                                    ro.string() + "' is not writable (Permission denied)\n");
    }
    EXPECT_TRUE(fs::is_empty(ro));
}

TEST_F(DemoTools, a_webm_output_prints_no_library_lines) {
    write_levels(dir_ / "a.avi", {0, 10});
    const fs::path out = dir_ / "s.webm";
    const auto r = run_command(std::string(SIDE_BY_SIDE_PATH) + " " + (dir_ / "a.avi").string() +
                               " " + (dir_ / "a.avi").string() + " --out " + out.string());
    EXPECT_EQ(r.status, 0) << r.output;
    // OpenCV's FFmpeg backend says "tag 'VP80' is not supported ... fallback" by itself.
    EXPECT_EQ(r.output, "side_by_side: 2 frames -> " + out.string() + "\n");
    EXPECT_EQ(read_all(out).size(), 2u);
}

TEST_F(DemoTools, usage_errors_read_the_same_in_every_tool) {
    const auto sbs = run_command(std::string(SIDE_BY_SIDE_PATH) + " only_one.mp4 --out o.mp4");
    EXPECT_EQ(sbs.status, 2) << sbs.output;
    EXPECT_EQ(sbs.output.rfind("side_by_side: error: ", 0), 0u) << sbs.output;
    EXPECT_EQ(std::count(sbs.output.begin(), sbs.output.end(), '\n'), 1) << sbs.output;
    const auto tool = run_command(std::string(FAP_TOOL_PATH) + " info");
    EXPECT_EQ(tool.status, 2) << tool.output;
    EXPECT_EQ(tool.output.rfind("fap_tool: error: ", 0), 0u) << tool.output;  // not "usage error:"
    EXPECT_EQ(std::count(tool.output.begin(), tool.output.end(), '\n'), 1) << tool.output;
    const auto help = run_command(std::string(FAP_TOOL_PATH) + " --help 2>/dev/null");
    EXPECT_EQ(help.status, 0);
    EXPECT_NE(help.output.find("Usage:"), std::string::npos) << help.output;
}

TEST_F(DemoTools, plot_draws_each_fap_in_its_own_panel_over_time) {
    fap::FapAnimation anim;
    anim.fps = 25;
    for (int i = 0; i < 50; ++i) {  // open_jaw rises 0 -> 490, stretch_l_cornerlip falls
        fap::FapFrame f;
        f.frame_number = static_cast<std::uint32_t>(i);
        f.set(3, 10 * i);
        f.set(6, -4 * i);
        anim.frames.push_back(f);
    }
    fap::write_fap_file(dir_ / "a.fap", anim);
    const fs::path png = dir_ / "plot.png";
    const auto r = run_command(std::string(FAP_TOOL_PATH) + " plot " + (dir_ / "a.fap").string() +
                               " --faps open_jaw,6 --size 600x300 --out " + png.string());
    ASSERT_EQ(r.status, 0) << r.output;
    const cv::Mat img = cv::imread(png.string());
    ASSERT_EQ(img.size(), cv::Size(600, 300));
    // The curve is the first series colour; find its highest point left and right in each panel.
    const cv::Vec3b curve(178, 114, 0);
    const auto curve_row = [&](int x0, int x1, int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            for (int x = x0; x < x1; ++x) {
                const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
                if (cv::norm(cv::Vec3i(p) - cv::Vec3i(curve)) < 60) {
                    return y;
                }
            }
        }
        return -1;
    };
    const int mid = 150;  // panels split the height in two
    const int jaw_left = curve_row(75, 120, 30, mid), jaw_right = curve_row(520, 580, 30, mid);
    const int lip_left = curve_row(75, 120, mid, 270), lip_right = curve_row(520, 580, mid, 270);
    ASSERT_GT(jaw_left, 0);
    ASSERT_GT(jaw_right, 0);
    ASSERT_GT(lip_left, 0);
    ASSERT_GT(lip_right, 0);
    EXPECT_GT(jaw_left, jaw_right + 40) << "open_jaw rises: its curve climbs to the right";
    EXPECT_LT(lip_left, lip_right - 40) << "FAP 6 falls: its curve drops to the right";
}

TEST_F(DemoTools, plot_rejects_a_bad_fap_an_unknown_output_and_a_missing_file) {
    fap::FapAnimation anim;
    anim.frames.resize(2);
    fap::write_fap_file(dir_ / "a.fap", anim);
    const std::string tool = std::string(FAP_TOOL_PATH) + " plot " + (dir_ / "a.fap").string();
    auto r = run_command(tool + " --faps 99 --out " + (dir_ / "p.png").string());
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("'99'"), std::string::npos) << r.output;
    r = run_command(tool + " --faps 3 --out " + (dir_ / "p.jpg").string());
    EXPECT_EQ(r.status, 2) << r.output;
    r = run_command(std::string(FAP_TOOL_PATH) + " plot " + (dir_ / "none.fap").string() +
                    " --faps 3 --out " + (dir_ / "p.png").string());
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("none.fap"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "p.png"));
}

TEST_F(DemoTools, side_by_side_shows_a_live_players_frame_of_each_source_frame) {
    // The source: 20 frames at levels 0, 10, ... 190. The live player's video: it started two
    // frames early (neutral, source -1), repeated source 3,
    // never showed source 5 (lost), and ended at source 15.
    std::vector<int> source, live;
    for (int i = 0; i < 20; ++i) {
        source.push_back(10 * i);
    }
    std::vector<long> shown = {-1, -1, 0, 1, 2, 3, 3, 3, 4, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
    std::ofstream log(dir_ / "frames.csv");
    log << "frame,source_frame,latency_ms\n";
    for (std::size_t j = 0; j < shown.size(); ++j) {
        live.push_back(shown[j] < 0 ? 250 : static_cast<int>(10 * shown[j]));
        log << j << "," << shown[j] << ",1.5\n";
    }
    log.close();
    write_levels(dir_ / "source.avi", source);
    write_levels(dir_ / "live.avi", live);
    const fs::path out = dir_ / "both.avi";
    const auto r =
            run_command(std::string(SIDE_BY_SIDE_PATH) + " " + (dir_ / "source.avi").string() +
                        " " + (dir_ / "live.avi").string() + " --labels in,live --frames-shown 2=" +
                        (dir_ / "frames.csv").string() + " --out " + out.string());
    ASSERT_EQ(r.status, 0) << r.output;
    const auto frames = read_all(out);
    ASSERT_EQ(frames.size(), 20u) << "one frame per source frame";
    for (int t = 0; t < 20; ++t) {
        const cv::Mat& f = frames[static_cast<std::size_t>(t)];
        ASSERT_EQ(f.size(), cv::Size(128, 48));
        const double left = f.at<cv::Vec3b>(10, 32)[0];
        const double right = f.at<cv::Vec3b>(10, 96)[0];
        // What the live player showed at source frame t: t itself, 4 for the lost 5, 15 after.
        const int want = t == 5 ? 4 : std::min(t, 15);
        EXPECT_NEAR(left, 10 * t, 6) << "frame " << t;
        EXPECT_NEAR(right, 10 * want, 6) << "frame " << t;
    }
}

TEST_F(DemoTools, side_by_side_refuses_a_bad_frame_log_naming_it) {
    write_levels(dir_ / "a.avi", {0, 10});
    std::ofstream(dir_ / "bad.csv") << "frame,shown\n0,1\n";
    const auto r = run_command(std::string(SIDE_BY_SIDE_PATH) + " " + (dir_ / "a.avi").string() +
                               " " + (dir_ / "a.avi").string() + " --frames-shown 2=" +
                               (dir_ / "bad.csv").string() + " --out " + (dir_ / "o.avi").string());
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("bad.csv"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("source_frame"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "o.avi"));
    const auto usage = run_command(std::string(SIDE_BY_SIDE_PATH) + " " +
                                   (dir_ / "a.avi").string() + " " + (dir_ / "a.avi").string() +
                                   " --frames-shown 3=x.csv --out " + (dir_ / "o.avi").string());
    EXPECT_EQ(usage.status, 2) << usage.output;
}

namespace {

std::string file_bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool is_char_device(const fs::path& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

}  // namespace

// side_by_side's --out is renamed onto its name at the end: one that is an input (under any
// name) is a usage error, and the input stays as it was.
TEST_F(DemoTools, side_by_side_refuses_an_output_that_is_an_input) {
    write_levels(dir_ / "a.avi", {0, 10});
    write_levels(dir_ / "b.avi", {20, 30});
    const std::string before = file_bytes(dir_ / "a.avi");
    fs::create_symlink("a.avi", dir_ / "l.avi");
    for (const fs::path& out : {dir_ / "a.avi", dir_ / "." / "a.avi", dir_ / "l.avi"}) {
        const auto r =
                run_command(std::string(SIDE_BY_SIDE_PATH) + " " + (dir_ / "a.avi").string() + " " +
                            (dir_ / "b.avi").string() + " --out " + out.string());
        EXPECT_EQ(r.status, 2) << r.output;
        EXPECT_NE(r.output.find("side_by_side: error: --out '" + out.string() +
                                "' is the input video 1"),
                  std::string::npos)
                << r.output;
        EXPECT_EQ(file_bytes(dir_ / "a.avi"), before);
    }
}

// An --out named like an existing folder fails before the first frame is composed, saying so.
TEST_F(DemoTools, side_by_side_refuses_a_folder_as_output_up_front) {
    write_levels(dir_ / "a.avi", {0, 10});
    fs::create_directory(dir_ / "X.mp4");
    const auto r =
            run_command(std::string(SIDE_BY_SIDE_PATH) + " " + (dir_ / "a.avi").string() + " " +
                        (dir_ / "a.avi").string() + " --out " + (dir_ / "X.mp4").string());
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_EQ(r.output, "side_by_side: error: cannot write '" + (dir_ / "X.mp4").string() +
                                "': it is a directory; expected a file name\n");
}

// fap_tool's outputs into a character device (through a link to /dev/null, so that a writer
// renaming over it would replace the link and not the device) or a FIFO are written through.
TEST_F(DemoTools, fap_tool_writes_through_a_device_or_a_fifo) {
    fap::FapAnimation anim;
    anim.frames.resize(4);
    anim.frames[2].set(3, 200);
    fap::write_fap_file(dir_ / "a.fap", anim);
    const std::string tool = std::string(FAP_TOOL_PATH);
    if (is_char_device("/dev/null")) {
        fs::create_symlink("/dev/null", dir_ / "null");
        const auto r = run_command(tool + " encode " + (dir_ / "a.fap").string() + " " +
                                   (dir_ / "null").string());
        EXPECT_EQ(r.status, 0) << r.output;
        EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "null")));
        EXPECT_TRUE(is_char_device("/dev/null"));
    }
    const fs::path fifo = dir_ / "pipe.fap";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    ASSERT_EQ(run_command(tool + " encode " + (dir_ / "a.fap").string() + " " +
                          (dir_ / "a.fapc").string())
                      .status,
              0);
    const auto r =
            run_command("/bin/sh -c 'cat " + fifo.string() + " > " + (dir_ / "got.fap").string() +
                        " & " + tool + " decode " + (dir_ / "a.fapc").string() + " " +
                        fifo.string() + "; s=$?; wait; exit $s'");
    EXPECT_EQ(r.status, 0) << r.output;
    struct stat st {};
    ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the FIFO was replaced";
    EXPECT_EQ(fap::read_fap_file(dir_ / "got.fap").frames.size(), 4U);
}

// A result printed to a standard output that cannot take it is an error, not an exit 0.
TEST_F(DemoTools, fap_tool_fails_when_its_standard_output_cannot_be_written) {
    if (!is_char_device("/dev/full")) {
        GTEST_SKIP() << "no /dev/full";
    }
    fap::FapAnimation anim;
    anim.frames.resize(2);
    fap::write_fap_file(dir_ / "a.fap", anim);
    for (const char* cmd : {" info ", " bitrate "}) {
        // The group's stderr goes to run_command's pipe, the tool's stdout to /dev/full.
        const auto r = run_command("{ " + std::string(FAP_TOOL_PATH) + cmd +
                                   (dir_ / "a.fap").string() + " > /dev/full; }");
        EXPECT_EQ(r.status, 1) << cmd << r.output;
        EXPECT_EQ(r.output,
                  "fap_tool: error: cannot write to standard output: No space left on "
                  "device\n");
    }
    EXPECT_TRUE(is_char_device("/dev/full"));
}
