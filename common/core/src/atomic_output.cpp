// SPDX-License-Identifier: MIT
// AtomicOutput / AtomicFile: the project's one "write a temporary, then rename" implementation.
#include "fap/atomic_output.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <string>
#include <system_error>
#include <utility>

#include "fap/error.hpp"

namespace fap {
namespace fs = std::filesystem;
namespace {

[[noreturn]] void fail(const fs::path& target, const std::string& why) {
    throw InputError("cannot write '" + target.string() + "': " + why);
}

// "frames/" names the folder "frames": the temporary must be its sibling, not inside it.
fs::path without_trailing_separator(fs::path p) { return p.has_filename() ? p : p.parent_path(); }

fs::path temp_sibling(const fs::path& target) {
    static std::atomic<unsigned long> next{0};
    fs::path temp = target;
    temp.replace_filename(target.stem().string() + ".partial-" + std::to_string(::getpid()) + "-" +
                          std::to_string(next.fetch_add(1)) + target.extension().string());
    return temp;
}

}  // namespace

void require_output_folder(const fs::path& target) {
    const fs::path parent = without_trailing_separator(target).parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec)) {
        fail(target, "folder '" + parent.string() + "' does not exist");
    }
}

AtomicOutput::AtomicOutput(fs::path target)
    : target_(without_trailing_separator(std::move(target))), temp_(temp_sibling(target_)) {
    require_output_folder(target_);
}

AtomicOutput::AtomicOutput(AtomicOutput&& other) noexcept
    : target_(std::move(other.target_)),
      temp_(std::move(other.temp_)),
      open_(std::exchange(other.open_, false)) {}

AtomicOutput::~AtomicOutput() { abort(); }

void AtomicOutput::commit() {
    FAP_REQUIRE(open_, "commit() once, and not after abort()");
    std::error_code ec;
    if (!fs::exists(temp_, ec)) {
        fail(target_, "nothing was written to '" + temp_.string() + "'");
    }
    fs::rename(temp_, target_, ec);
    if (ec) {
        fail(target_, "renaming '" + temp_.string() + "' onto it failed: " + ec.message());
    }
    open_ = false;
}

void AtomicOutput::abort() noexcept {
    if (open_) {
        open_ = false;
        std::error_code ec;
        fs::remove_all(temp_, ec);
    }
}

AtomicFile::AtomicFile(fs::path target) : AtomicFile(AtomicOutput(std::move(target))) {}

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

}  // namespace fap
