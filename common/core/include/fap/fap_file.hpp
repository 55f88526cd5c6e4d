// SPDX-License-Identifier: MIT
// The ASCII .fap file format (Xface / MPEG-4 tools / Greta / VREng): reader and canonical writer.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/fap_frame.hpp"

namespace fap {

/// A whole .fap animation. Frame i plays at i / fps seconds (its timestamp_ns says so);
/// frame_number keeps the number written in the file (files count from 0 or from 1).
struct FapAnimation {
    std::string version = "2.1";
    std::string name = "fapcast";
    double fps = 25.0;
    std::vector<FapFrame> frames;
};

/// Thrown for a malformed file: "file:line: expected ..., found ...".
class FapParseError : public InputError {
public:
    FapParseError(std::string source, int line, const std::string& what_expected);
    [[nodiscard]] const std::string& source() const { return source_; }
    [[nodiscard]] int line() const { return line_; }

private:
    std::string source_;
    int line_;
};

/// Parses .fap text. Tolerates comments (# lines), tabs, CRLF, trailing blanks, names with
/// spaces, 69-token (Greta) masks and Greta's single-value FAP 1. Rejects anything else with a
/// FapParseError; never returns a truncated animation. `source` names the text in messages.
[[nodiscard]] FapAnimation parse_fap(std::string_view text, const std::string& source);
/// Reads and parses a file; throws InputError when it cannot be read.
[[nodiscard]] FapAnimation read_fap_file(const std::filesystem::path& path);

/// Canonical text: "version name fps nframes", then per frame a 68-token mask line and a value
/// line, LF endings. The name's spaces become '_'. parse_fap(format_fap(a)) == a.
[[nodiscard]] std::string format_fap(const FapAnimation& anim);
/// Writes format_fap(anim) to `path` through an AtomicFile; throws InputError naming `path`.
void write_fap_file(const std::filesystem::path& path, const FapAnimation& anim);

/// Throws InputError (prefixed with `source`) unless the header is one parse_fap accepts: a
/// numeric version (or none: "2.1") and an fps in [0.1, 10000]. format_fap checks it, so no
/// writer emits a file the reader rejects.
void check_fap_header(const FapAnimation& anim, const std::string& source);

/// A line recover_fap left out, with why: `source:line: what was expected`.
struct SkippedFapLine {
    int line = 0;
    std::string why;
};

/// The frames of a recording cut short (a FapRecorder's partial file after a crash, or a .fap
/// truncated at any byte) or damaged: the header's frame count is ignored, every complete frame
/// (mask and value line, each ending in a newline) that parses is kept, a cut-off last frame is
/// dropped, and a damaged line is skipped (with the frame it belongs to) and reading goes on at
/// the next line: one bad line loses one frame, not the rest. The lines skipped go to
/// `skipped` when given. A header that does not parse is a FapParseError naming `source`.
[[nodiscard]] FapAnimation recover_fap(std::string_view text, const std::string& source,
                                       std::vector<SkippedFapLine>* skipped = nullptr);
/// recover_fap on a file's contents; throws InputError naming `path` when it cannot be read.
[[nodiscard]] FapAnimation recover_fap_file(const std::filesystem::path& path,
                                            std::vector<SkippedFapLine>* skipped = nullptr);

/// Records an animation frame by frame so that a crash (kill -9, power cut of the process)
/// loses at most the frame in flight: each frame is appended to a partial file beside the
/// target (AtomicOutput's temporary, "t.partial-<pid>-<n>.fap") and handed to the kernel at
/// once; commit() writes the canonical file under the target's name and removes the partial.
/// Destroyed without commit() (an error), it removes the partial. After a crash the partial
/// stays, and recover_fap_file (`fap_tool recover`) turns it into a .fap. A target that is a
/// character device or a FIFO (/dev/null, /dev/stdout) gets no partial: the frames are kept in
/// memory and the whole file is written into it by finish().
class FapRecorder {
public:
    /// Throws InputError naming `target` when its folder does not exist or `fps` is out of range.
    FapRecorder(const std::filesystem::path& target, std::string name, double fps);
    /// Appends one frame; throws InputError naming the target when the write fails (disk full).
    void append(const FapFrame& frame);
    /// The partial file (the target itself when it is a device or a FIFO).
    [[nodiscard]] const std::filesystem::path& partial_path() const;
    [[nodiscard]] std::size_t frames() const { return anim_.frames.size(); }
    /// Writes the whole animation to a temporary beside the target and checks it (commit()'s
    /// first half); throws InputError naming the target when it cannot be written.
    void finish();
    /// finish() if not done, then renames the file onto the target and removes the partial.
    void commit();

private:
    void flush();

    std::filesystem::path target_;
    std::optional<AtomicFile> partial_;
    FapAnimation anim_;
    std::optional<AtomicFile> final_;
};

}  // namespace fap
