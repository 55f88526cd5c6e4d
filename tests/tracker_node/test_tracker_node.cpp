// SPDX-License-Identifier: MIT
// The built tracker_node run as a user runs it: outputs, bad input, signals, DDS, real video.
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
