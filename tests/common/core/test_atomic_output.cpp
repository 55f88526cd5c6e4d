// SPDX-License-Identifier: MIT
// fap::AtomicOutput / AtomicFile: commit, abort, temporary names, errors naming the file.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "temp_folder.hpp"

namespace fs = std::filesystem;

namespace {

class AtomicOutputTest : public fap::testing::TempFolderTest {
protected:
    [[nodiscard]] std::vector<std::string> entries() const {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(dir_)) {
            names.push_back(e.path().filename().string());
        }
        return names;
    }
};

std::string read_all(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The InputError message of `f()`; fails the test when it does not throw one.
template <typename F>
std::string input_error(F&& f) {
    try {
        f();
    } catch (const fap::InputError& e) {
        return e.what();
    }
    ADD_FAILURE() << "no fap::InputError";
    return {};
}

TEST_F(AtomicOutputTest, nothing_under_the_target_until_commit) {
    const fs::path target = dir_ / "a.txt";
    fap::AtomicFile f(target);
    f.stream() << "whole\n";
    EXPECT_FALSE(fs::exists(target));
    f.commit();
    EXPECT_EQ(read_all(target), "whole\n");
    EXPECT_EQ(entries(), std::vector<std::string>{"a.txt"});
}

TEST_F(AtomicOutputTest, commit_replaces_an_existing_file_byte_for_byte) {
    const fs::path target = dir_ / "b.bin";
    fap::write_file_atomically(target, "old");
    const std::string bytes("x\0y\r\n\xff", 6);
    fap::write_file_atomically(target, bytes);
    EXPECT_EQ(read_all(target), bytes);
    EXPECT_EQ(entries(), std::vector<std::string>{"b.bin"});
}

TEST_F(AtomicOutputTest, destruction_or_abort_before_commit_leaves_nothing) {
    {
        fap::AtomicFile f(dir_ / "a.txt");
        f.stream() << "half";
    }
    {
        fap::AtomicFile f(dir_ / "b.txt");
        f.stream() << "half";
        f.abort();
        EXPECT_TRUE(entries().empty());
    }
    {
        // A folder written by someone else (a frame sequence) goes the same way.
        fap::AtomicOutput frames(dir_ / "frames");
        fs::create_directory(frames.temp_path());
        std::ofstream(frames.temp_path() / "frame_00000.png") << "png";
    }
    EXPECT_TRUE(entries().empty());
}

TEST_F(AtomicOutputTest, a_folder_written_by_another_library_is_committed_whole) {
    fap::AtomicOutput frames(dir_ / "frames/");  // the trailing separator still names "frames"
    EXPECT_EQ(frames.target(), dir_ / "frames");
    EXPECT_EQ(frames.temp_path().parent_path(), dir_);
    fs::create_directory(frames.temp_path());
    std::ofstream(frames.temp_path() / "frame_00000.png") << "png";
    frames.commit();
    EXPECT_EQ(read_all(dir_ / "frames" / "frame_00000.png"), "png");
    EXPECT_EQ(entries(), std::vector<std::string>{"frames"});
}

TEST_F(AtomicOutputTest, temporaries_are_siblings_with_pid_counter_and_extension) {
    const fs::path target = dir_ / "clip.mp4";
    std::set<fs::path> temps;
    std::vector<fap::AtomicOutput> outputs;
    for (int i = 0; i < 100; ++i) {
        outputs.emplace_back(target);
        const fs::path& t = outputs.back().temp_path();
        EXPECT_EQ(t.parent_path(), dir_);
        EXPECT_EQ(t.extension(), ".mp4");  // codecs pick the container from it
        EXPECT_EQ(
                t.filename().string().rfind("clip.partial-" + std::to_string(::getpid()) + "-", 0),
                0u)
                << t;
        temps.insert(t);
    }
    EXPECT_EQ(temps.size(), outputs.size());
}

TEST_F(AtomicOutputTest, another_process_writing_the_same_target_gets_another_temporary) {
    const fs::path target = dir_ / "same.txt";
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        ::close(fds[0]);
        const fap::AtomicOutput out(target);
        const std::string name = out.temp_path().string();
        const bool sent =
                ::write(fds[1], name.data(), name.size()) == static_cast<ssize_t>(name.size());
        ::_exit(sent ? 0 : 1);
    }
    ::close(fds[1]);
    const fap::AtomicOutput mine(target);
    std::string theirs;
    char buf[512];
    ssize_t n = 0;
    while ((n = ::read(fds[0], buf, sizeof buf)) > 0) {
        theirs.append(buf, static_cast<std::size_t>(n));
    }
    ::close(fds[0]);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    EXPECT_FALSE(theirs.empty());
    EXPECT_NE(theirs, mine.temp_path().string());
}

TEST_F(AtomicOutputTest, a_missing_folder_is_an_error_naming_the_file) {
    const fs::path target = dir_ / "no_such_dir" / "c.txt";
    const std::string msg = input_error([&] { fap::write_file_atomically(target, "x"); });
    EXPECT_NE(msg.find("cannot write '" + target.string() + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
    EXPECT_NE(input_error([&] { fap::require_output_folder(target); }).find("no_such_dir"),
              std::string::npos);
}

TEST_F(AtomicOutputTest, commit_without_anything_written_names_the_file) {
    const fs::path target = dir_ / "empty.mp4";
    fap::AtomicOutput out(target);  // e.g. an encoder that never created its file
    const std::string msg = input_error([&] { out.commit(); });
    EXPECT_NE(msg.find(target.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("nothing was written"), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(target));
}

TEST_F(AtomicOutputTest, a_failing_rename_is_an_input_error_not_a_filesystem_error) {
    const fs::path target = dir_ / "taken";
    fs::create_directory(target);
    std::ofstream(target / "keep") << "a non-empty folder cannot be replaced by a file";
    fap::AtomicOutput out(target);
    std::ofstream(out.temp_path()) << "x";
    const std::string msg = input_error([&] { out.commit(); });
    EXPECT_NE(msg.find("cannot write '" + target.string() + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("renaming"), std::string::npos) << msg;
}

// A file output named like an existing folder fails before anything is written (it
// used to fail at the rename, after the whole run).
TEST_F(AtomicOutputTest, a_file_onto_a_folder_fails_up_front_naming_it) {
    const fs::path target = dir_ / "taken";
    fs::create_directory(target);
    const std::string msg = input_error([&] { fap::AtomicFile f(target); });
    EXPECT_EQ(msg,
              "cannot write '" + target.string() + "': it is a directory; expected a file name");
    EXPECT_EQ(entries().size(), 1U);  // only the folder
}

TEST_F(AtomicOutputTest, a_failing_write_is_detected_at_commit) {
    if (!fs::exists("/dev/full")) {
        GTEST_SKIP() << "no /dev/full";
    }
    // The temporary is /dev/full in disguise: every write fails with ENOSPC, as on a full disk.
    const fs::path target = dir_ / "full.txt";
    fap::AtomicOutput out(target);
    fs::create_symlink("/dev/full", out.temp_path());
    fap::AtomicFile f(std::move(out));
    f.stream() << "frame,state\n";
    const std::string msg = input_error([&] { f.commit(); });
    EXPECT_NE(msg.find("cannot write '" + target.string() + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("No space left on device"), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(target));
    f.abort();
    EXPECT_TRUE(entries().empty());  // the link is gone, /dev/full itself is untouched
    EXPECT_TRUE(fs::exists("/dev/full"));
}

TEST_F(AtomicOutputTest, commit_twice_is_a_contract_error) {
    fap::AtomicFile f(dir_ / "once.txt");
    f.commit();
    EXPECT_THROW(f.commit(), std::logic_error);
}

}  // namespace
