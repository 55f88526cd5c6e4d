// SPDX-License-Identifier: MIT
// The ASCII .fap file format (Xface / MPEG-4 tools / Greta / VREng): reader and canonical writer.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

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

}  // namespace fap
