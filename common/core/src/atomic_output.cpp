// SPDX-License-Identifier: MIT
// AtomicOutput / AtomicFile: the project's one "write a temporary, then rename" implementation.
#include "fap/atomic_output.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <iostream>
#include <string>
#include <system_error>
#include <utility>

#include "fap/error.hpp"
#include "output_paths.hpp"

namespace fap {
namespace fs = std::filesystem;
namespace {

[[noreturn]] void fail(const fs::path& target, const std::string& why) {
    throw InputError("cannot write '" + target.string() + "': " + why);
}

using detail::without_trailing_separator;

fs::path temp_sibling(const fs::path& target) {
    static std::atomic<unsigned long> next{0};
    fs::path temp = target;
    temp.replace_filename(target.stem().string() + ".partial-" + std::to_string(::getpid()) + "-" +
                          std::to_string(next.fetch_add(1)) + target.extension().string());
    return temp;
}

std::string errno_text() { return std::generic_category().message(errno); }

// The folder an output is created in: it must exist (for a Folder output: its nearest existing
// ancestor, the writer creates the rest) and be writable.
void require_writable_folder(const fs::path& target, const fs::path& dest, OutputKind kind) {
    fs::path parent = dest.parent_path();
    std::error_code ec;
    if (kind == OutputKind::Folder) {
        while (!parent.empty() && !fs::exists(fs::symlink_status(parent, ec))) {
            parent = parent.parent_path();
        }
    }
    const fs::path folder = parent.empty() ? fs::path(".") : parent;
    if (!fs::is_directory(folder, ec)) {
        fail(target, "folder '" + folder.string() + "' does not exist");
    }
    if (::access(folder.c_str(), W_OK | X_OK) != 0) {
        fail(target, "folder '" + folder.string() + "' is not writable (" + errno_text() + ")");
    }
}

/// Where an output goes: the file a rename replaces, or the stream written in place.
struct Destination {
    fs::path path;
    bool through = false;
};

Destination inspect(const fs::path& target, OutputKind kind) {
    struct stat st {};
    if (::stat(target.c_str(), &st) == 0 && (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode))) {
        const char* what = S_ISCHR(st.st_mode) ? "a character device" : "a FIFO";
        if (kind != OutputKind::Stream) {
            fail(target, std::string("it is ") + what +
                                 "; this output is written by a library that needs a regular "
                                 "file (a new name or an existing file)");
        }
        // Opened by its own name, which also follows /dev/stdout's /proc links to a pipe.
        if (::access(target.c_str(), W_OK) != 0) {
            fail(target,
                 std::string("it is ") + what + " that cannot be written (" + errno_text() + ")");
        }
        return {target, true};
    }
    const fs::path dest = detail::follow_links(target);
    std::error_code ec;
    if (fs::is_symlink(fs::symlink_status(dest, ec))) {
        fail(target, "too many levels of symbolic links");
    }
    const fs::file_status s = fs::status(dest, ec);
    if (fs::is_directory(s) && kind != OutputKind::Folder) {
        fail(target, "it is a directory; expected a file name");
    }
    if (fs::exists(s) && !fs::is_regular_file(s) && !fs::is_directory(s)) {
        fail(target,
             "it is neither a regular file nor a folder (a block device or a socket?); "
             "expected a file name");
    }
    require_writable_folder(target, dest, kind);
    return {dest, false};
}

}  // namespace

void check_output(const fs::path& target, OutputKind kind) {
    (void)inspect(without_trailing_separator(target), kind);
}

bool is_stream_file(const fs::path& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 && (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode));
}

void require_output_folder(const fs::path& target) {
    const fs::path parent = without_trailing_separator(target).parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec)) {
        fail(target, "folder '" + parent.string() + "' does not exist");
    }
}

AtomicOutput::AtomicOutput(fs::path target, OutputKind kind)
    : target_(without_trailing_separator(std::move(target))) {
    Destination d = inspect(target_, kind);
    dest_ = std::move(d.path);
    through_ = d.through;
    temp_ = through_ ? dest_ : temp_sibling(dest_);
}

AtomicOutput::AtomicOutput(AtomicOutput&& other) noexcept
    : target_(std::move(other.target_)),
      dest_(std::move(other.dest_)),
      temp_(std::move(other.temp_)),
      through_(other.through_),
      open_(std::exchange(other.open_, false)) {}

AtomicOutput::~AtomicOutput() { abort(); }

void AtomicOutput::commit() {
    FAP_REQUIRE(open_, "commit() once, and not after abort()");
    if (through_) {  // written in place: nothing to rename
        open_ = false;
        return;
    }
    std::error_code ec;
    if (!fs::exists(temp_, ec)) {
        fail(target_, "nothing was written to '" + temp_.string() + "'");
    }
    fs::rename(temp_, dest_, ec);
    if (ec) {
        fail(target_, "renaming '" + temp_.string() + "' onto it failed: " + ec.message());
    }
    open_ = false;
}

void AtomicOutput::abort() noexcept {
    if (open_) {
        open_ = false;
        if (!through_) {  // never remove a device or a FIFO
            std::error_code ec;
            fs::remove_all(temp_, ec);
        }
    }
}

AtomicFile::AtomicFile(fs::path target)
    : AtomicFile(AtomicOutput(std::move(target), OutputKind::Stream)) {}

AtomicFile::AtomicFile(AtomicOutput output) : output_(std::move(output)) {
    std::error_code ec;
    if (fs::is_directory(output_.target(), ec)) {
        fail(output_.target(), "it is a directory; expected a file name");
    }
    errno = 0;
    out_.open(output_.temp_path(), std::ios::binary | std::ios::trunc);
    if (!out_) {
        fail(output_.target(),
             "cannot create '" + output_.temp_path().string() +
                     "': " + (errno != 0 ? std::generic_category().message(errno) : "open failed"));
    }
}

void AtomicFile::commit() {
    if (out_.is_open()) {
        finish();
    }
    output_.commit();
}

void AtomicFile::finish() {
    FAP_REQUIRE(out_.is_open(), "finish() once, and not after abort()");
    const bool failed_before_flush = out_.fail();
    errno = 0;
    out_.flush();
    const int flush_errno = errno;
    const bool flushed = !out_.fail();
    out_.close();
    if (!flushed || out_.fail()) {
        std::string why = "writing '" + output_.temp_path().string() + "' failed";
        // errno only explains a failure that happened just now, not one from an earlier write.
        why += !failed_before_flush && flush_errno != 0
                       ? ": " + std::generic_category().message(flush_errno)
                       : std::string(" (disk full?)");
        fail(output_.target(), why);
    }
}

void AtomicFile::abort() noexcept {
    out_.close();
    output_.abort();
}

void write_file_atomically(const fs::path& target, std::string_view contents) {
    AtomicFile file(target);
    file.stream().write(contents.data(), static_cast<std::streamsize>(contents.size()));
    file.commit();
}

void flush_standard_output() {
    errno = 0;
    std::cout.flush();
    int e = errno;
    bool failed = !std::cout;
    errno = 0;
    // A write that failed earlier leaves its bytes in stdio's buffer: flushing again says why.
    if (std::fflush(stdout) != 0 || std::ferror(stdout) != 0) {
        failed = true;
        e = e != 0 ? e : errno;
    }
    if (failed) {
        std::cout.clear();
        std::clearerr(stdout);
        throw InputError(
                "cannot write to standard output: " +
                (e != 0 ? std::generic_category().message(e) : std::string("the write failed")));
    }
}

}  // namespace fap
