// SPDX-License-Identifier: MIT
// Every program's main(): what a run throws becomes one message line and an exit code, worded
// the same way in every fapcast program.
#pragma once

#include <CLI/CLI.hpp>
#include <exception>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <utility>

namespace fap::program {

/// The exit codes of every fapcast program (a program may add its own above these, e.g.
/// compare_fap's 3 for a missed --require).
inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 1;  ///< bad input (a file, a stream), a failed write, a bug
inline constexpr int kExitUsage = 2;  ///< a bad command line: nothing was read or written

/// Thrown for --help (parse_command_line does): run_main prints text() to stdout and returns 0.
class HelpRequested : public std::exception {
public:
    explicit HelpRequested(std::string text) : text_(std::move(text)) {}
    [[nodiscard]] const std::string& text() const { return text_; }
    [[nodiscard]] const char* what() const noexcept override { return "help requested"; }

private:
    std::string text_;
};

/// app.parse(argc, argv), with --help (and --help-all) thrown as HelpRequested(app.help()) and
/// any other CLI11 error as a UsageError carrying CLI11's message and "(see --help)".
void parse_command_line(CLI::App& app, int argc, const char* const* argv);

/// The body of a program's main: what it returns is the exit code.
using MainBody = std::function<int(int argc, char** argv)>;

/// Runs body(argc, argv) and returns its exit code. What it throws becomes one line on stderr
/// and an exit code, the same in every program:
///   HelpRequested                         -> its text on stdout, 0
///   fap::UsageError, CLI::ParseError      -> "<program>: error: <message>", 2
///   fap::InputError, other std::exception -> "<program>: error: <message>", 1
///   std::logic_error (a broken contract)  -> "<program>: internal error: <message>", 1
/// The message has its control bytes escaped (fap::printable), so bytes from a file never reach
/// the terminal raw, and it is always one line. (What a library would print on its own before
/// it, OpenCV's FFmpeg backend, libpng, Cyclone DDS, is caught where fapcast calls it:
/// fap::StderrCapture, the transport's log sink.)
[[nodiscard]] int run_main(std::string_view program, int argc, char** argv, const MainBody& body);
/// The same, writing to `out` and `err` instead of stdout and stderr (for tests).
[[nodiscard]] int run_main(std::string_view program, int argc, char** argv, const MainBody& body,
                           std::ostream& out, std::ostream& err);

}  // namespace fap::program
