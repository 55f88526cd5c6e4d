// SPDX-License-Identifier: MIT
// What a library prints to stderr by itself during one call, caught so that fapcast can report
// the outcome in its own words (one line) instead.
#pragma once

#include <string>

namespace fap {

/// While it lives, whatever the process writes to file descriptor 2 goes to a temporary file
/// instead of the terminal: for a call into a library that prints its own lines (OpenCV's FFmpeg
/// backend on a codec tag, libpng's warnings), which fapcast either does not need or folds into
/// its own error message. Keep the span short: another thread's stderr lines in the meantime
/// are caught too, and a thread that reads none of them loses them. If stderr cannot be
/// redirected, nothing is caught and text() is empty. One at a time per process.
class StderrCapture {
public:
    StderrCapture();
    ~StderrCapture();
    StderrCapture(const StderrCapture&) = delete;
    StderrCapture& operator=(const StderrCapture&) = delete;

    /// Ends the capture (stderr is the terminal again) and returns what was caught; later calls
    /// return the same text.
    std::string text();

private:
    int saved_ = -1;  ///< the real stderr while capturing
    int file_ = -1;   ///< the temporary the lines go to
    std::string text_;
};

/// The first line of `text` that has anything but blanks (without its newline), or "".
[[nodiscard]] std::string first_line(const std::string& text);

}  // namespace fap
