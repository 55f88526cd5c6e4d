// SPDX-License-Identifier: MIT
// fap::AtomicOutput / AtomicFile: commit, abort, temporary names, errors naming the file, special
// files; fap::RunFiles: a run's files told apart by identity and committed together.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/run_files.hpp"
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
    fap::AtomicOutput out(target, fap::OutputKind::Folder);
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

bool is_char_device(const fs::path& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

// The UsageError message of `f()`; fails the test when it does not throw one.
template <typename F>
std::string usage_error(F&& f) {
    try {
        f();
    } catch (const fap::UsageError& e) {
        return e.what();
    }
    ADD_FAILURE() << "no fap::UsageError";
    return {};
}

// A character device is written through, never replaced. Reached through a link in the test's
// folder, so that a writer that renamed over it would replace the link, not /dev/null itself.
TEST_F(AtomicOutputTest, a_character_device_is_written_through_not_replaced) {
    if (!is_char_device("/dev/null")) {
        GTEST_SKIP() << "no /dev/null";
    }
    const fs::path null = dir_ / "null";
    fs::create_symlink("/dev/null", null);
    fap::AtomicFile f(null);
    EXPECT_EQ(f.temp_path(), null);  // no temporary
    f.stream() << "{}\n";
    f.commit();
    EXPECT_TRUE(fs::is_symlink(fs::symlink_status(null)));
    EXPECT_TRUE(is_char_device("/dev/null"));
    EXPECT_EQ(entries(), std::vector<std::string>{"null"});
    fap::write_file_atomically(null, "again");  // and abort() never removes it
    { fap::AtomicFile dropped(null); }
    EXPECT_TRUE(fs::is_symlink(fs::symlink_status(null)));
    EXPECT_TRUE(is_char_device("/dev/null"));
    EXPECT_TRUE(fap::is_stream_file(null));
    EXPECT_FALSE(fap::is_stream_file(dir_));
}

TEST_F(AtomicOutputTest, a_fifo_is_written_through_not_replaced) {
    const fs::path fifo = dir_ / "pipe";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    // A reader first (non-blocking, so the test does not wait for a writer), then the write.
    const int fd = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
    ASSERT_GE(fd, 0);
    fap::write_file_atomically(fifo, "through the pipe\n");
    char buf[64] = {};
    const ssize_t n = ::read(fd, buf, sizeof buf);
    ::close(fd);
    EXPECT_EQ(std::string(buf, n > 0 ? static_cast<std::size_t>(n) : 0U), "through the pipe\n");
    struct stat st {};
    ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the FIFO was replaced";
    EXPECT_EQ(entries(), std::vector<std::string>{"pipe"});
}

// A symbolic link is written through: the file it points to is replaced, the link stays a link.
TEST_F(AtomicOutputTest, a_symlink_is_written_through_and_stays_a_link) {
    fs::create_directory(dir_ / "real");
    fap::write_file_atomically(dir_ / "real" / "r.json", "old");
    fs::create_symlink("real/r.json", dir_ / "link.json");
    fap::write_file_atomically(dir_ / "link.json", "new");
    EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "link.json")));
    EXPECT_EQ(read_all(dir_ / "real" / "r.json"), "new");
    // A link to nothing yet creates the file it names.
    fs::create_symlink("real/made.json", dir_ / "dangling.json");
    {
        fap::AtomicFile f(dir_ / "dangling.json");
        EXPECT_EQ(f.temp_path().parent_path(), dir_ / "real");  // beside the file replaced
        f.stream() << "made";
        f.commit();
    }
    EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "dangling.json")));
    EXPECT_EQ(read_all(dir_ / "real" / "made.json"), "made");
    EXPECT_EQ(read_all(dir_ / "dangling.json"), "made");
    // A loop of links is refused, naming the file.
    fs::create_symlink("loop_b", dir_ / "loop_a");
    fs::create_symlink("loop_a", dir_ / "loop_b");
    EXPECT_NE(input_error([&] {
                  fap::write_file_atomically(dir_ / "loop_a", "x");
              }).find("symbolic links"),
              std::string::npos);
}

// A library that writes a file of its own (a video, an image) cannot write into a device or a
// FIFO: refused up front, naming the file and what it is.
TEST_F(AtomicOutputTest, a_file_output_onto_a_device_or_fifo_is_refused_up_front) {
    ASSERT_EQ(::mkfifo((dir_ / "pipe.mp4").c_str(), 0600), 0);
    std::string msg = input_error([&] { fap::AtomicOutput out(dir_ / "pipe.mp4"); });
    EXPECT_EQ(msg, "cannot write '" + (dir_ / "pipe.mp4").string() +
                           "': it is a FIFO; this output is written by a library that needs a "
                           "regular file (a new name or an existing file)");
    if (is_char_device("/dev/null")) {
        fs::create_symlink("/dev/null", dir_ / "null.mp4");
        msg = input_error([&] { fap::check_output(dir_ / "null.mp4", fap::OutputKind::File); });
        EXPECT_NE(msg.find("it is a character device"), std::string::npos) << msg;
        EXPECT_TRUE(is_char_device("/dev/null"));
    }
    // A file output onto a folder fails before anything is written, for every kind of file.
    fs::create_directory(dir_ / "taken.mp4");
    msg = input_error([&] { fap::AtomicOutput out(dir_ / "taken.mp4"); });
    EXPECT_EQ(msg, "cannot write '" + (dir_ / "taken.mp4").string() +
                           "': it is a directory; expected a file name");
}

// As root every folder is writable: the check then runs in a child that gave up root.
TEST_F(AtomicOutputTest, an_output_in_a_folder_it_cannot_write_is_refused_up_front) {
    fs::create_directory(dir_ / "ro");
    fs::permissions(dir_, fs::perms::owner_all | fs::perms::group_exec | fs::perms::others_exec);
    fs::permissions(dir_ / "ro", fs::perms::owner_read | fs::perms::owner_exec |
                                         fs::perms::group_exec | fs::perms::others_exec);
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        ::close(fds[0]);
        if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) {
            ::_exit(3);
        }
        std::string msg = "no error";
        try {
            fap::check_output(dir_ / "ro" / "s.json", fap::OutputKind::Stream);
        } catch (const fap::InputError& e) {
            msg = e.what();
        }
        const bool sent =
                ::write(fds[1], msg.data(), msg.size()) == static_cast<ssize_t>(msg.size());
        ::_exit(sent ? 0 : 1);
    }
    ::close(fds[1]);
    std::string msg;
    char buf[512];
    for (ssize_t n = 0; (n = ::read(fds[0], buf, sizeof buf)) > 0;) {
        msg.append(buf, static_cast<std::size_t>(n));
    }
    ::close(fds[0]);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    fs::permissions(dir_ / "ro", fs::perms::owner_all);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "could not drop root";
    EXPECT_EQ(msg, "cannot write '" + (dir_ / "ro" / "s.json").string() + "': folder '" +
                           (dir_ / "ro").string() + "' is not writable (Permission denied)");
}

TEST_F(AtomicOutputTest, same_file_sees_through_dots_links_and_hard_links) {
    fap::write_file_atomically(dir_ / "j.fap", "x");
    fs::create_directory(dir_ / "sub");
    fs::create_hard_link(dir_ / "j.fap", dir_ / "hard.fap");
    fs::create_symlink("j.fap", dir_ / "soft.fap");
    fs::create_symlink("sub", dir_ / "subl");
    for (const fs::path& p :
         {dir_ / "." / "j.fap", dir_ / "sub" / ".." / "j.fap", dir_ / "hard.fap", dir_ / "soft.fap",
          dir_ / "subl" / ".." / "j.fap"}) {
        EXPECT_TRUE(fap::same_file(dir_ / "j.fap", p)) << p;
    }
    // New names: the canonical folder and the name, and a dangling link is the name it points to.
    EXPECT_TRUE(fap::same_file(dir_ / "subl" / "new.json", dir_ / "sub" / "." / "new.json"));
    fs::create_symlink("sub/new.json", dir_ / "to_new.json");
    EXPECT_TRUE(fap::same_file(dir_ / "to_new.json", dir_ / "sub" / "new.json"));
    EXPECT_FALSE(fap::same_file(dir_ / "j.fap", dir_ / "sub" / "j.fap"));
    EXPECT_FALSE(fap::same_file(dir_ / "a.json", dir_ / "b.json"));
    // Relative names against the working folder: "x" and "./x".
    const fs::path cwd = fs::current_path();
    fs::current_path(dir_);
    EXPECT_TRUE(fap::same_file("j.fap", "./j.fap"));
    EXPECT_TRUE(fap::same_file("new.txt", "sub/../new.txt"));
    fs::current_path(cwd);
    // A stream is never "the same file": two outputs may both go to /dev/null.
    if (is_char_device("/dev/null")) {
        EXPECT_FALSE(fap::same_file("/dev/null", "/dev/null"));
    }
}

TEST_F(AtomicOutputTest, run_files_refuse_two_outputs_on_one_file_and_an_output_on_an_input) {
    fap::write_file_atomically(dir_ / "j.fap", "x");
    fs::create_hard_link(dir_ / "j.fap", dir_ / "hard.fap");
    {
        fap::RunFiles files;
        files.input("--fap", dir_ / "j.fap");
        files.output("--stats-json", dir_ / "j.fap");
        EXPECT_EQ(usage_error([&] { files.check_names(); }),
                  "--stats-json '" + (dir_ / "j.fap").string() +
                          "' is the --fap: an output must not overwrite an input");
    }
    {
        fap::RunFiles files;
        files.input("--fap", dir_ / "j.fap");
        files.output("--stats-json", dir_ / "hard.fap");
        EXPECT_EQ(usage_error([&] { files.check(); }),
                  "--stats-json '" + (dir_ / "hard.fap").string() + "' is the --fap '" +
                          (dir_ / "j.fap").string() +
                          "' (the same file): an output must not overwrite an input");
    }
    {
        fap::RunFiles files;
        files.output("--track-out", dir_ / "p_neutral.png");
        files.output("--points-out's image", dir_ / "." / "p_neutral.png", fap::OutputKind::File);
        EXPECT_EQ(usage_error([&] { files.check_names(); }),
                  "--track-out '" + (dir_ / "p_neutral.png").string() +
                          "' and --points-out's image '" + (dir_ / "." / "p_neutral.png").string() +
                          "' are the same file; give each output a name of its own");
    }
    {
        // A file inside a folder output would go when the folder is replaced at the end.
        fap::RunFiles files;
        files.output("--out", dir_ / "frames", fap::OutputKind::Folder);
        files.output("--stats-json", dir_ / "frames" / "s.json");
        EXPECT_NE(usage_error([&] { files.check_names(); }).find("inside the --out folder"),
                  std::string::npos);
    }
    {
        // Streams and names not requested are no collision; distinct files are fine.
        fap::RunFiles files;
        files.input("--fap", dir_ / "j.fap");
        files.output("--stats-json", "");
        files.output("--frame-log", "");
        files.output("--out", dir_ / "a.mp4", fap::OutputKind::File);
        files.output("--record-fap", dir_ / "r.fap");
        if (is_char_device("/dev/null")) {
            files.output("--track-out", "/dev/null");
            files.output("--init-out", "/dev/null");
        }
        EXPECT_NO_THROW(files.check());
    }
    {
        // An output that names an existing folder fails in check(), before any work.
        fs::create_directory(dir_ / "x.mp4");
        fap::RunFiles files;
        files.output("--out", dir_ / "x.mp4", fap::OutputKind::File);
        EXPECT_NO_THROW(files.check_names());
        EXPECT_EQ(input_error([&] { files.check(); }),
                  "cannot write '" + (dir_ / "x.mp4").string() +
                          "': it is a directory; expected a file name");
        fap::RunFiles missing;
        missing.output("--stats-json", dir_ / "nope" / "s.json");
        EXPECT_NE(input_error([&] { missing.check(); }).find("does not exist"), std::string::npos);
    }
}

// Every writer is finished (flushed and checked) before any is renamed: one failing leaves none.
TEST_F(AtomicOutputTest, run_files_commit_finishes_every_output_before_renaming_any) {
    if (!is_char_device("/dev/full")) {
        GTEST_SKIP() << "no /dev/full";
    }
    fap::RunFiles files;
    fap::AtomicFile first(dir_ / "first.json");
    fap::AtomicOutput out(dir_ / "full.csv");
    fs::create_symlink("/dev/full", out.temp_path());  // its writes fail as on a full disk
    fap::AtomicFile second(std::move(out));
    std::vector<std::string> order;
    files.add(first);
    files.add([&] { order.push_back("finish"); }, [&] { order.push_back("commit"); });
    files.add(second);
    first.stream() << "{}\n";
    second.stream() << "frame\n";
    const std::string msg = input_error([&] { files.commit(); });
    EXPECT_NE(msg.find("full.csv"), std::string::npos) << msg;
    EXPECT_EQ(order, std::vector<std::string>{"finish"});  // no commit once a finish failed
    EXPECT_FALSE(fs::exists(dir_ / "first.json"));
    second.abort();
    first.abort();
    EXPECT_TRUE(entries().empty());
    EXPECT_TRUE(is_char_device("/dev/full"));

    fap::RunFiles ok;
    fap::AtomicFile a(dir_ / "a.txt");
    std::optional<fap::AtomicFile> b(std::in_place, dir_ / "b.txt");
    std::optional<fap::AtomicFile> not_requested;
    std::unique_ptr<fap::AtomicFile> c = std::make_unique<fap::AtomicFile>(dir_ / "c.txt");
    ok.add(a);
    ok.add(b);
    ok.add(not_requested);
    ok.add(c);
    ok.commit();
    EXPECT_EQ(entries().size(), 3U);
}

// Standard output that cannot be written is an error, not a silent exit 0 (`> /dev/full`).
TEST_F(AtomicOutputTest, a_failing_standard_output_is_an_input_error) {
    if (!is_char_device("/dev/full")) {
        GTEST_SKIP() << "no /dev/full";
    }
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        const int full = ::open("/dev/full", O_WRONLY);
        if (full < 0 || ::dup2(full, STDOUT_FILENO) < 0) {
            ::_exit(3);
        }
        std::cout << "a summary nobody will read\n";
        try {
            fap::flush_standard_output();
        } catch (const fap::InputError& e) {
            ::_exit(std::string(e.what()) ==
                                    "cannot write to standard output: No space left on device"
                            ? 0
                            : 2);
        }
        ::_exit(1);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0) << "1: no error; 2: another message; 3: no /dev/full";
}

}  // namespace
