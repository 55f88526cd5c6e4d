// SPDX-License-Identifier: MIT
// The .fap reader and writer: every real file, round trips, and malformed input with line numbers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "fap/fap_file.hpp"
#include "run_command.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path kFapDir = fs::path(FAP_SHARED_DATA) / "fap";

std::vector<fs::path> real_fap_files() {
    std::vector<fs::path> files;
    if (fs::is_directory(kFapDir)) {
        for (const auto& e : fs::recursive_directory_iterator(kFapDir)) {
            if (e.is_regular_file() && e.path().extension() == ".fap") {
                files.push_back(e.path());
            }
        }
    }
    std::sort(files.begin(), files.end());
    return files;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// The header's declared frame count, read independently of the parser under test.
long long declared_frames(const std::string& text) {
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        if (!line.empty() && line[0] != '#') {
            std::istringstream tokens(line);
            std::vector<std::string> t;
            for (std::string s; tokens >> s;) {
                t.push_back(s);
            }
            return std::stoll(t.back());
        }
    }
    return -1;
}

TEST(FapFile, every_real_file_loads_with_its_declared_frame_count) {
    const auto files = real_fap_files();
    if (files.empty()) {
        GTEST_SKIP() << "no real .fap files under " << kFapDir;
    }
    EXPECT_GE(files.size(), 41u);
    for (const auto& path : files) {
        SCOPED_TRACE(path.string());
        const auto anim = fap::read_fap_file(path);
        EXPECT_EQ(static_cast<long long>(anim.frames.size()), declared_frames(slurp(path)));
        EXPECT_GT(anim.fps, 0);
        ASSERT_FALSE(anim.frames.empty());
        for (std::size_t i = 1; i < anim.frames.size(); ++i) {
            EXPECT_GT(anim.frames[i].timestamp_ns, anim.frames[i - 1].timestamp_ns);
        }
    }
}

TEST(FapFile, real_file_facts_match_their_readme) {
    if (!fs::is_directory(kFapDir)) {
        GTEST_SKIP() << "no " << kFapDir;
    }
    // xface-new/joy.fap: CRLF, 25 fps, 108 frames, 42 FAPs (3-26, 39-42, 48-60, 63).
    const auto joy = fap::read_fap_file(kFapDir / "xface-new/joy.fap");
    EXPECT_EQ(joy.version, "2.1");
    EXPECT_EQ(joy.fps, 25);
    ASSERT_EQ(joy.frames.size(), 108u);
    EXPECT_EQ(joy.frames.front().frame_number, 0u);
    EXPECT_EQ(joy.frames.back().frame_number, 107u);
    EXPECT_EQ(joy.frames[0].count(), 42);
    EXPECT_TRUE(joy.frames[0].has(63));
    EXPECT_FALSE(joy.frames[0].has(31));
    // The CRLF copy and the LF copy hold the same animation.
    const auto joy_lf = fap::read_fap_file(kFapDir / "copperdong-Xface/joy.fap");
    EXPECT_EQ(joy.frames, joy_lf.frames);

    // vreng/eyes.fap numbers its frames from 1.
    const auto eyes = fap::read_fap_file(kFapDir / "vreng/eyes.fap");
    EXPECT_EQ(eyes.version, "2.0");
    EXPECT_EQ(eyes.fps, 2);
    EXPECT_EQ(eyes.frames.front().frame_number, 1u);
    EXPECT_EQ(eyes.frames.back().frame_number, 52u);

    // vreng/jag.fap: tab-separated values, all 66 low-level FAPs, big head angles.
    const auto jag = fap::read_fap_file(kFapDir / "vreng/jag.fap");
    EXPECT_EQ(jag.frames.size(), 169u);
    EXPECT_EQ(jag.frames[0].count(), 66);

    // Greta: a name with spaces, 69-token masks, a single-value FAP 1.
    const auto welcome = fap::read_fap_file(kFapDir / "greta/1-Welcome_1.fap");
    ASSERT_EQ(welcome.frames.size(), 1u);
    EXPECT_TRUE(welcome.frames[0].has(1));
    EXPECT_EQ(welcome.frames[0].viseme.select1, 0);
    const auto au2 = fap::read_fap_file(kFapDir / "greta/AU_Interpolation_2.fap");
    EXPECT_EQ(au2.name, "AU Interpolation_2.fap");
    EXPECT_EQ(au2.frames[0].value(3), 73);
    EXPECT_EQ(au2.frames[0].value(5), -362);

    // xface-new/beg.fap adds FAP 19-20 for a blink in frames 29-34 only.
    const auto beg = fap::read_fap_file(kFapDir / "xface-new/beg.fap");
    EXPECT_FALSE(beg.frames[28].has(19));
    EXPECT_TRUE(beg.frames[29].has(19));
    EXPECT_TRUE(beg.frames[34].has(20));
    EXPECT_FALSE(beg.frames[35].has(19));
}

TEST(FapFile, canonical_writer_round_trips_every_real_file_exactly) {
    const auto files = real_fap_files();
    if (files.empty()) {
        GTEST_SKIP() << "no real .fap files";
    }
    for (const auto& path : files) {
        SCOPED_TRACE(path.string());
        auto anim = fap::read_fap_file(path);
        for (char& c : anim.name) {
            c = c == ' ' ? '_' : c;  // the writer cannot keep spaces in the one-token name
        }
        const std::string text = fap::format_fap(anim);
        EXPECT_EQ(text.find('\r'), std::string::npos);
        const auto again = fap::parse_fap(text, "canonical");
        EXPECT_EQ(again.version, anim.version);
        EXPECT_EQ(again.name, anim.name);
        EXPECT_EQ(again.fps, anim.fps);
        EXPECT_EQ(again.frames, anim.frames);
        EXPECT_EQ(fap::format_fap(again), text);  // canonical form is a fixed point
    }
}

TEST(FapFile, synthetic_animation_with_fap1_and_fap2_round_trips_through_a_file) {
    fap::FapAnimation anim;
    anim.name = "synthetic";
    anim.fps = 12.5;
    for (int i = 0; i < 5; ++i) {
        fap::FapFrame f;
        f.frame_number = static_cast<std::uint32_t>(i);
        f.timestamp_ns = static_cast<std::int64_t>(i * 80'000'000LL);
        f.set_viseme({static_cast<std::uint8_t>(i), 3, 40, i % 2 == 0});
        f.set_expression({1, 63, 6, static_cast<std::uint8_t>(i * 10), true, false});
        f.set(3, 100 * i);
        f.set(48, -31416);
        if (i == 3) {
            f.set(68, 7);  // the mask changes mid-stream
        }
        anim.frames.push_back(f);
    }
    const fs::path path = fs::temp_directory_path() / "fapcast_test_roundtrip.fap";
    fap::write_fap_file(path, anim);
    const auto back = fap::read_fap_file(path);
    fs::remove(path);
    for (const auto& e : fs::directory_iterator(path.parent_path())) {
        const std::string ours = "fapcast_test_roundtrip.partial-" + std::to_string(::getpid());
        EXPECT_NE(e.path().filename().string().rfind(ours, 0), 0u) << "left behind: " << e.path();
    }
    EXPECT_EQ(back.fps, 12.5);
    EXPECT_EQ(back.frames, anim.frames);
}

TEST(FapFile, tolerates_comments_tabs_crlf_trailing_blanks_and_floats) {
    const std::string mask(68 * 2 - 1, ' ');
    std::string m = "1";
    for (int i = 2; i <= 68; ++i) {
        m += i == 3 ? " 1" : " 0";
    }
    const std::string text = "# made by hand\r\n2.1 name 25 2 \r\n" + m +
                             "\r\n0\t1 2 3 0\t-12.4 \r\n\r\n" + m +
                             "\n# between frames\n1 4 5 6 1 7\t\n";
    const auto anim = fap::parse_fap(text, "inline");
    ASSERT_EQ(anim.frames.size(), 2u);
    EXPECT_EQ(anim.frames[0].viseme, (fap::Viseme{1, 2, 3, false}));
    EXPECT_EQ(anim.frames[0].value(3), -12);
    EXPECT_EQ(anim.frames[1].value(3), 7);
    EXPECT_EQ(anim.frames[1].timestamp_ns, 40'000'000);
}

std::string mask_with(std::initializer_list<int> faps, int tokens = 68) {
    std::string m;
    for (int i = 1; i <= tokens; ++i) {
        bool on = false;
        for (int f : faps) {
            on = on || f == i;
        }
        m += (i > 1 ? " " : "") + std::string(on ? "1" : "0");
    }
    return m;
}

struct Malformed {
    const char* what;
    std::string text;
    int line;
    const char* expect;  // a fragment the message must contain
};

TEST(FapFile, malformed_input_is_rejected_with_file_and_line) {
    const std::string m3 = mask_with({3});
    const std::string m3_5 = mask_with({3, 5});
    const std::string m1 = mask_with({1});
    const std::string m2 = mask_with({2});
    const std::vector<Malformed> cases = {
            {"empty file", "", 1, "empty file"},
            {"only comments", "# nothing\n# here\n", 3, "empty file"},
            {"header too short", "2.1 name 25\n", 1, "4 fields"},
            {"version not a number", "v2 name 25 1\n" + m3 + "\n0 1\n", 1, "version"},
            // Found by fuzz_fap_reader: read, then refused by the writer (format_fap).
            {"version of 33 characters", std::string(33, '1') + " name 25 1\n" + m3 + "\n0 1\n", 1,
             "at most 32 characters"},
            {"fps not a number", "2.1 name fast 1\n", 1, "fps"},
            {"fps zero", "2.1 name 0 1\n", 1, "fps"},
            {"negative frame count", "2.1 name 25 -1\n", 1, "frame count"},
            {"frame count not an integer", "2.1 name 25 1.5\n", 1, "frame count"},
            {"mask of 67 tokens", "2.1 n 25 1\n" + m3.substr(2) + "\n0 1\n", 2, "found 67"},
            {"mask of 70 tokens", "2.1 n 25 1\n" + m3 + " 0 0\n0 1\n", 2, "found 70"},
            {"mask token 2", "2.1 n 25 1\n2" + m3.substr(1) + "\n0 1\n", 2, "0 or 1"},
            {"mask token letter",
             "2.1 n 25 1\n" + m3.substr(0, 10) + "x" + m3.substr(11) + "\n0 1\n", 2, "'x'"},
            {"Greta extra token not 0", "2.1 n 25 1\n" + m3 + " 1\n0 1\n", 2, "69th"},
            {"value line cut short", "2.1 n 25 1\n" + m3_5 + "\n0 1\n", 3, "expected 2 values"},
            {"value line too long", "2.1 n 25 1\n" + m3 + "\n0 1 2\n", 3, "found 2"},
            {"letter in a value", "2.1 n 25 1\n" + m3_5 + "\n0 1 2a\n", 3, "'2a'"},
            {"frame number not a number", "2.1 n 25 1\n" + m3 + "\nzero 1\n", 3, "frame number"},
            {"negative frame number", "2.1 n 25 1\n" + m3 + "\n-1 1\n", 3, "frame number"},
            {"missing value line", "2.1 n 25 1\n" + m3 + "\n", 3, "value line of frame 0"},
            {"fewer frames than declared", "2.1 n 25 3\n" + m3 + "\n0 1\n" + m3 + "\n1 1\n", 6,
             "mask line of frame 2"},
            {"more frames than declared", "2.1 n 25 1\n" + m3 + "\n0 1\n" + m3 + "\n1 1\n", 4,
             "end of file"},
            {"viseme select out of range", "2.1 n 25 1\n" + m1 + "\n0 15 0 0 0\n", 3,
             "viseme_select1"},
            {"viseme blend out of range", "2.1 n 25 1\n" + m1 + "\n0 1 2 64 0\n", 3,
             "viseme_blend"},
            {"expression with 5 values", "2.1 n 25 1\n" + m2 + "\n0 1 2 3 4 0\n", 3,
             "expected 6 values"},
            {"expression select out of range", "2.1 n 25 1\n" + m2 + "\n0 7 0 0 0 0 0\n", 3,
             "expression_select1"},
            {"value beyond 32 bits", "2.1 n 25 1\n" + m3 + "\n0 99999999999\n", 3, "32-bit"},
            {"NaN value", "2.1 n 25 1\n" + m3 + "\n0 nan\n", 3, "'nan'"},
            {"comment hides the second frame", "2.1 n 25 2\n" + m3 + "\n0 1\n#" + m3 + "\n#1 1\n",
             6, "mask line of frame 1"},
    };
    EXPECT_GE(cases.size(), 20u);
    for (const auto& c : cases) {
        SCOPED_TRACE(c.what);
        try {
            (void)fap::parse_fap(c.text, "bad.fap");
            ADD_FAILURE() << "accepted: " << c.what;
        } catch (const fap::FapParseError& e) {
            EXPECT_EQ(e.line(), c.line) << e.what();
            EXPECT_EQ(e.source(), "bad.fap");
            const std::string msg = e.what();
            EXPECT_EQ(msg.rfind("bad.fap:" + std::to_string(c.line) + ": ", 0), 0u) << msg;
            EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
        }
    }
}

TEST(FapFile, a_frame_rate_nothing_can_play_is_refused_naming_file_and_value) {
    const std::string m3 = mask_with({3});
    // 1e-300 passed the reader before and then broke the player and the replay.
    for (const std::string fps :
         {"1e-300", "0.05", "0", "-0", "-25", "nan", "inf", "1e300", "10000.5"}) {
        SCOPED_TRACE(fps);
        try {
            (void)fap::parse_fap("2.1 n " + fps + " 1\n" + m3 + "\n0 1\n", "odd.fap");
            ADD_FAILURE() << "accepted fps " << fps;
        } catch (const fap::FapParseError& e) {
            EXPECT_EQ(std::string(e.what()),
                      "odd.fap:1: expected a frame rate in [0.1, 10000] "
                      "as the header's fps field, found '" +
                              fps + "'");
        }
    }
    for (const std::string fps : {"0.1", "25", "10000"}) {
        EXPECT_NO_THROW((void)fap::parse_fap("2.1 n " + fps + " 1\n" + m3 + "\n0 1\n", "ok"))
                << fps;
    }
    fap::FapAnimation a;
    a.fps = 1e-300;
    EXPECT_THROW((void)fap::format_fap(a), fap::InputError);  // nor written
}

TEST(FapFile, control_bytes_from_the_file_are_escaped_in_the_message) {
    const std::string m3 = mask_with({3});
    try {
        (void)fap::parse_fap("2.1 n 25 1\n" + m3 + "\n0 \x1b]0;owned\x07\n", "t.fap");
        ADD_FAILURE() << "accepted";
    } catch (const fap::FapParseError& e) {
        const std::string msg = e.what();
        EXPECT_EQ(msg.find('\x1b'), std::string::npos) << msg;
        EXPECT_EQ(msg.find('\x07'), std::string::npos) << msg;
        EXPECT_NE(msg.find("'\\x1b]0;owned\\x07'"), std::string::npos) << msg;
    }
}

TEST(FapFile, unreadable_file_is_an_input_error_naming_it) {
    try {
        (void)fap::read_fap_file("/nonexistent/dir/x.fap");
        FAIL();
    } catch (const fap::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.fap"), std::string::npos);
    }
    EXPECT_THROW(fap::write_fap_file("/nonexistent/dir/y.fap", {}), fap::InputError);
}

// ---- fap_tool info, run as a user would -------------------------------------------------------

fap::testing::CommandResult run_tool(const std::string& args) {
    return fap::testing::run_command(std::string(FAP_TOOL_PATH) + " " + args);
}

TEST(FapTool, info_prints_json_for_a_real_file) {
    const fs::path joy = kFapDir / "xface-new/joy.fap";
    if (!fs::exists(joy)) {
        GTEST_SKIP() << "no " << joy;
    }
    const auto r = run_tool("info " + joy.string());
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("\"frames\": 108"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("\"fps\": 25"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("\"masked_faps\""), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("\"open_jaw\""), std::string::npos) << r.output;
}

TEST(FapTool, info_on_a_damaged_file_exits_non_zero_with_file_and_line) {
    const fs::path path = fs::temp_directory_path() / "fapcast_damaged.fap";
    {
        std::ofstream out(path);
        out << "2.1 damaged 25 2\n"
            << mask_with({3, 5}) << "\n0 10 20\n"
            << mask_with({3, 5}) << "\n1 10\n";
    }
    const auto r = run_tool("info " + path.string());
    fs::remove(path);
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find(path.string() + ":5:"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("\"frames\""), std::string::npos) << "no partial JSON: " << r.output;
}

TEST(FapTool, usage_errors_exit_2_and_help_exits_0) {
    EXPECT_EQ(run_tool("").status, 2);
    EXPECT_EQ(run_tool("info").status, 2);
    EXPECT_EQ(run_tool("frobnicate x").status, 2);
    const auto help = run_tool("--help");
    EXPECT_EQ(help.status, 0);
    EXPECT_NE(help.output.find("info"), std::string::npos) << help.output;
}

// A recording cut at any byte (kill -9) gives back exactly its complete frames.
TEST(FapRecover, a_file_cut_at_any_byte_keeps_its_whole_frames) {
    fap::FapAnimation anim;
    anim.name = "cut";
    for (int i = 0; i < 6; ++i) {
        fap::FapFrame f;
        f.frame_number = static_cast<std::uint32_t>(i);
        f.set(3, 100 * i);
        f.set(19, -7 * i);
        anim.frames.push_back(f);
    }
    const std::string text = "# a comment\n" + fap::format_fap(anim);
    const fap::FapAnimation full = fap::parse_fap(text, "full");
    std::size_t last = 0;
    for (std::size_t cut = text.find('\n', 12) + 1; cut <= text.size(); ++cut) {
        const fap::FapAnimation back = fap::recover_fap(text.substr(0, cut), "cut");
        // Complete frames are those whose value line ends (with its newline) before the cut.
        std::size_t whole = 0;
        std::size_t nl = text.find('\n', 12);
        for (std::size_t k = 0; k < 2 * full.frames.size(); ++k) {
            nl = text.find('\n', nl + 1);
            if (nl < cut && k % 2 == 1) {
                whole = (k + 1) / 2;
            }
        }
        ASSERT_EQ(back.frames.size(), whole) << "cut at byte " << cut;
        EXPECT_GE(back.frames.size(), last);
        last = back.frames.size();
        for (std::size_t i = 0; i < back.frames.size(); ++i) {
            EXPECT_EQ(back.frames[i], full.frames[i]);
        }
    }
    EXPECT_EQ(last, full.frames.size());
    EXPECT_THROW((void)fap::recover_fap("# only a comment\n", "c"), fap::FapParseError);
    // A damaged header leaves nothing to read: an error with its line.
    std::string bad_header = text;
    bad_header.replace(bad_header.find(" 25 "), 4, " x ");
    EXPECT_THROW((void)fap::recover_fap(bad_header, "bad_header"), fap::FapParseError);
}

// One damaged line loses its frame, not the frames after it: every other frame is kept, in
// order, and the skipped line is named (a damaged value line, a torn mask, an extra line).
TEST(FapRecover, a_damaged_line_loses_its_frame_and_keeps_the_good_ones) {
    fap::FapAnimation anim;
    anim.name = "d";
    anim.fps = 25;
    for (int i = 0; i < 6; ++i) {
        fap::FapFrame f;
        f.frame_number = static_cast<std::uint32_t>(i);
        f.set(3, 100 * i);
        f.set(19, -7 * i);
        anim.frames.push_back(f);
    }
    const std::string text = fap::format_fap(anim);
    std::vector<std::string> lines;
    for (std::size_t at = 0; at < text.size();) {
        const std::size_t nl = text.find('\n', at);
        lines.emplace_back(text.substr(at, nl - at));
        at = nl + 1;
    }
    ASSERT_EQ(lines.size(), 13U);  // header, then a mask and a value line per frame
    const auto join = [](const std::vector<std::string>& l) {
        std::string out;
        for (const auto& x : l) {
            out += x + "\n";
        }
        return out;
    };
    // Frame 2's value line (file line 7) garbled; frame 3's mask (line 8) torn; an extra line.
    std::vector<std::string> value = lines;
    value[6] = "2 x 1";
    std::vector<std::string> mask = lines;
    mask[7] = mask[7].substr(0, 20);
    std::vector<std::string> extra = lines;
    extra.insert(extra.begin() + 5, "garbage line");
    for (const auto& [name, damaged, lost] :
         {std::tuple{"value", value, 2}, std::tuple{"mask", mask, 3},
          std::tuple{"extra", extra, -1}}) {
        std::vector<fap::SkippedFapLine> skipped;
        const fap::FapAnimation back = fap::recover_fap(join(damaged), name, &skipped);
        ASSERT_EQ(back.frames.size(), lost < 0 ? 6U : 5U) << name;
        std::size_t k = 0;
        for (int i = 0; i < 6; ++i) {
            if (i != lost) {
                fap::FapFrame expected = anim.frames[static_cast<std::size_t>(i)];
                // A .fap holds no times: a frame's is its place (1/fps apart).
                expected.timestamp_ns = static_cast<std::int64_t>(k) * 40'000'000;
                EXPECT_EQ(back.frames[k++], expected) << name << " frame " << i;
            }
        }
        ASSERT_FALSE(skipped.empty()) << name;
        const int line = std::string(name) == "value" ? 7 : (std::string(name) == "mask" ? 8 : 6);
        EXPECT_NE(skipped.front().why.find(std::string(name) + ":" + std::to_string(line) + ": "),
                  std::string::npos)
                << skipped.front().why;
    }
}

// The recorder's partial holds every appended frame at once (no buffering that a
// kill -9 would lose), is refused by the reader, and commit() leaves only the canonical file.
TEST(FapRecorder, the_partial_holds_every_frame_and_commit_leaves_only_the_file) {
    const fs::path dir = fs::temp_directory_path() / ("fap_rec_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    fap::FapAnimation anim;
    anim.name = "rec";
    {
        fap::FapRecorder rec(dir / "r.fap", "rec", 25.0);
        EXPECT_EQ(rec.partial_path().parent_path(), dir);
        for (int i = 0; i < 5; ++i) {
            fap::FapFrame f;
            f.frame_number = static_cast<std::uint32_t>(i);
            f.set(3, 50 * i);
            rec.append(f);
            anim.frames.push_back(f);
            // Read while the recorder is open, as after a crash.
            const std::string now = slurp(rec.partial_path());
            EXPECT_EQ(fap::recover_fap(now, "partial").frames.size(),
                      static_cast<std::size_t>(i + 1));
            EXPECT_THROW((void)fap::parse_fap(now, "partial"), fap::FapParseError);
        }
        EXPECT_FALSE(fs::exists(dir / "r.fap"));
        rec.commit();
        EXPECT_FALSE(fs::exists(rec.partial_path()));
    }
    EXPECT_EQ(slurp(dir / "r.fap"), fap::format_fap(anim));
    {
        fap::FapRecorder dropped(dir / "d.fap", "d", 25.0);
        dropped.append(anim.frames[0]);
    }  // destroyed without commit: an error path leaves nothing
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
    EXPECT_THROW(fap::FapRecorder(dir / "no" / "x.fap", "x", 25.0), fap::InputError);
    EXPECT_THROW(fap::FapRecorder(dir / "x.fap", "x", 1e300), fap::InputError);
    fs::remove_all(dir);
}

// No writer emits a header the reader rejects.
TEST(FapFile, the_writer_refuses_a_header_the_reader_would_reject) {
    fap::FapAnimation a;
    a.version = "beta";
    EXPECT_THROW((void)fap::format_fap(a), fap::InputError);
    a.version = "2.1";
    for (const double fps : {0.0, -1.0, 1e300, 20000.0}) {
        a.fps = fps;
        EXPECT_THROW((void)fap::format_fap(a), fap::InputError) << fps;
    }
    a.fps = 10000;
    EXPECT_NO_THROW((void)fap::parse_fap(fap::format_fap(a), "ok"));
}

// A folder given as an input is named as one, not read as an empty file.
TEST(FapFile, a_folder_as_input_is_named_as_a_folder) {
    const fs::path dir = fs::temp_directory_path();
    try {
        (void)fap::read_fap_file(dir);
        ADD_FAILURE() << "no error";
    } catch (const fap::InputError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "cannot read .fap file '" + dir.string() + "': it is a directory, not a file");
    }
    try {
        (void)fap::read_fap_file(dir / "no-such.fap");
        ADD_FAILURE() << "no error";
    } catch (const fap::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no-such.fap': No such file or directory"),
                  std::string::npos)
                << e.what();
    }
}

}  // namespace
