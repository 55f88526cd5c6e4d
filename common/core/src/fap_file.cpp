// SPDX-License-Identifier: MIT
// .fap reader (tolerant of the real-world quirks in mpeg4-fba.md §7) and canonical writer.
#include "fap/fap_file.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <system_error>

#include "fap/atomic_output.hpp"
#include "fap/printable.hpp"
#include "fap/read_file.hpp"

namespace fap {
namespace {

constexpr int kGretaMaskTokens = kNumFaps + 1;  // Greta writes one trailing extra 0
constexpr int kVisemeValues = 4;
constexpr int kExpressionValues = 6;

/// Splits text into lines (LF or CRLF) and lines into blank-separated tokens, with 1-based
/// line numbers; skips '#' comment lines and blank lines.
class LineReader {
public:
    explicit LineReader(std::string_view text) : text_(text) {}

    /// Next significant line's tokens; false at end of text.
    bool next(std::vector<std::string_view>& tokens) {
        while (pos_ < text_.size()) {
            std::size_t end = text_.find('\n', pos_);
            if (end == std::string_view::npos) {
                end = text_.size();
            }
            std::string_view line = text_.substr(pos_, end - pos_);
            pos_ = end + 1;
            ++line_;
            tokenize(line, tokens);
            if (tokens.empty() || tokens.front().front() == '#') {
                continue;
            }
            return true;
        }
        ++line_;  // errors at end of text point just past the last line
        pos_ = text_.size() + 1;
        return false;
    }

    [[nodiscard]] int line() const { return line_; }

private:
    static void tokenize(std::string_view line, std::vector<std::string_view>& tokens) {
        tokens.clear();
        std::size_t i = 0;
        auto blank = [](char c) {
            return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
        };
        while (i < line.size()) {
            while (i < line.size() && blank(line[i])) {
                ++i;
            }
            const std::size_t start = i;
            while (i < line.size() && !blank(line[i])) {
                ++i;
            }
            if (i > start) {
                tokens.push_back(line.substr(start, i - start));
            }
        }
    }

    std::string_view text_;
    std::size_t pos_ = 0;
    int line_ = 0;
};

std::string quoted(std::string_view token) {
    constexpr std::size_t kMaxShown = 24;
    std::string out;
    out.reserve(kMaxShown + 5);
    out += '\'';
    out += printable(token.substr(0, kMaxShown));
    if (token.size() > kMaxShown) {
        out += "...";
    }
    out += '\'';
    return out;
}

std::optional<long long> parse_integer(std::string_view t) {
    if (!t.empty() && t.front() == '+') {
        t.remove_prefix(1);
    }
    long long v = 0;
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc{} || p != t.data() + t.size() || t.empty()) {
        return std::nullopt;
    }
    return v;
}

// The frame rates a header may give, in frames/s. Below the least, frame i's time (i / fps) and
// the step between frames overflow 64-bit nanoseconds in a long file, and the player and the
// replay cannot use them; the reader and the writer hold to the same range.
constexpr double kMinFapFps = 0.1;
constexpr double kMaxFapFps = 10000;

// What a header's version may be: a number such as 2.1, of at most this many characters; the
// reader and the writer hold to the same rule, so whatever is read can be written again.
constexpr std::size_t kMaxVersionLength = 32;

std::optional<double> parse_real(std::string_view t) {
    if (!t.empty() && t.front() == '+') {
        t.remove_prefix(1);
    }
    double v = 0;
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc{} || p != t.data() + t.size() || t.empty() || !std::isfinite(v)) {
        return std::nullopt;
    }
    return v;
}

std::string format_number(double v) {
    char buf[64];
    auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
    return ec == std::errc{} ? std::string(buf, p) : std::to_string(v);
}

class Parser {
public:
    Parser(std::string_view text, std::string source) : lines_(text), source_(std::move(source)) {}

    FapAnimation run() {
        FapAnimation anim;
        parse_header(anim);
        anim.frames.reserve(static_cast<std::size_t>(std::min(declared_frames_, 1'000'000LL)));
        for (long long i = 0; i < declared_frames_; ++i) {
            FapFrame frame = parse_mask(i);
            parse_values(frame, i);
            frame.timestamp_ns = static_cast<std::int64_t>(
                    std::llround(static_cast<double>(i) / anim.fps * 1e9));
            anim.frames.push_back(frame);
        }
        if (lines_.next(tokens_)) {
            fail("expected end of file after the " + std::to_string(declared_frames_) +
                 " frames the header declares, found more data starting with " +
                 quoted(tokens_[0]));
        }
        return anim;
    }

private:
    [[noreturn]] void fail(const std::string& what) const {
        throw FapParseError(source_, lines_.line(), what);
    }

    void parse_header(FapAnimation& anim) {
        if (!lines_.next(tokens_)) {
            fail("expected header 'version name fps nframes', found an empty file");
        }
        if (tokens_.size() < 4) {
            fail("expected header 'version name fps nframes' (4 fields), found " +
                 std::to_string(tokens_.size()) + " field(s)");
        }
        if (tokens_[0].size() > kMaxVersionLength || !parse_real(tokens_[0])) {
            fail("expected a numeric version such as 2.1 (at most " +
                 std::to_string(kMaxVersionLength) +
                 " characters) as the first header field, "
                 "found " +
                 quoted(tokens_[0]));
        }
        anim.version = std::string(tokens_[0]);
        // The name may contain spaces (Greta), so fps and nframes are the last two fields.
        const std::size_t n = tokens_.size();
        anim.name.clear();
        for (std::size_t i = 1; i + 2 < n; ++i) {
            if (i > 1) {
                anim.name += ' ';
            }
            anim.name.append(tokens_[i]);
        }
        const auto fps = parse_real(tokens_[n - 2]);
        if (!fps || !(*fps >= kMinFapFps && *fps <= kMaxFapFps)) {
            fail("expected a frame rate in [" + format_number(kMinFapFps) + ", " +
                 format_number(kMaxFapFps) + "] as the header's fps field, found " +
                 quoted(tokens_[n - 2]));
        }
        anim.fps = *fps;
        const auto frames = parse_integer(tokens_[n - 1]);
        if (!frames || *frames < 0 || *frames > 100'000'000) {
            fail("expected a non-negative frame count as the header's last field, found " +
                 quoted(tokens_[n - 1]));
        }
        declared_frames_ = *frames;
    }

    FapFrame parse_mask(long long index) {
        if (!lines_.next(tokens_)) {
            fail("expected the mask line of frame " + std::to_string(index) +
                 " (the header declares " + std::to_string(declared_frames_) +
                 " frames), found end of file");
        }
        const auto count = static_cast<int>(tokens_.size());
        if (count != kNumFaps && count != kGretaMaskTokens) {
            fail("expected a mask line of 68 values (0 or 1) for frame " + std::to_string(index) +
                 ", found " + std::to_string(count) + " tokens");
        }
        FapFrame frame;
        for (int k = 0; k < count; ++k) {
            const std::string_view t = tokens_[static_cast<std::size_t>(k)];
            if (t != "0" && t != "1") {
                fail("expected mask token " + std::to_string(k + 1) + " to be 0 or 1, found " +
                     quoted(t));
            }
            if (k < kNumFaps) {
                frame.mask.set(static_cast<std::size_t>(k), t == "1");
            } else if (t != "0") {
                fail("expected the 69th mask token (Greta's trailing extra) to be 0, found " +
                     quoted(t));
            }
        }
        return frame;
    }

    void parse_values(FapFrame& frame, long long index) {
        if (!lines_.next(tokens_)) {
            fail("expected the value line of frame " + std::to_string(index) +
                 ", found end of file");
        }
        const auto number = parse_integer(tokens_[0]);
        if (!number || *number < 0 || *number > std::numeric_limits<std::uint32_t>::max()) {
            fail("expected a non-negative frame number as the first token of the value line, "
                 "found " +
                 quoted(tokens_[0]));
        }
        frame.frame_number = static_cast<std::uint32_t>(*number);

        int expected = 0;
        for (int n = 1; n <= kNumFaps; ++n) {
            if (frame.has(n)) {
                expected += n == 1 ? kVisemeValues : n == 2 ? kExpressionValues : 1;
            }
        }
        const auto found = static_cast<int>(tokens_.size()) - 1;
        // Greta writes a single value for a masked FAP 1 where the standard layout has four.
        const bool short_viseme = frame.has(1) && found == expected - (kVisemeValues - 1);
        if (found != expected && !short_viseme) {
            fail("expected " + std::to_string(expected) +
                 " values after the frame number (one per masked FAP, " +
                 "4 for FAP 1, 6 for FAP 2), found " + std::to_string(found));
        }
        std::size_t t = 1;
        auto next_value = [&](const std::string& what) -> std::int32_t {
            const std::string_view token = tokens_[t++];
            const auto v = parse_real(token);
            if (!v) {
                fail("expected a number for " + what + ", found " + quoted(token));
            }
            const double r = std::round(*v);
            if (r < std::numeric_limits<std::int32_t>::min() ||
                r > std::numeric_limits<std::int32_t>::max()) {
                fail("expected " + what + " to fit a 32-bit FAP value, found " + quoted(token));
            }
            return static_cast<std::int32_t>(r);
        };
        auto next_field = [&](const char* what, int max) -> std::uint8_t {
            const std::int32_t v = next_value(what);
            if (v < 0 || v > max) {
                fail(std::string("expected ") + what + " in 0.." + std::to_string(max) +
                     ", found " + std::to_string(v));
            }
            return static_cast<std::uint8_t>(v);
        };
        if (frame.has(1)) {
            Viseme v;
            v.select1 = next_field("viseme_select1", kNumVisemes - 1);
            if (!short_viseme) {
                v.select2 = next_field("viseme_select2", kNumVisemes - 1);
                v.blend = next_field("viseme_blend", 63);
                v.def = next_field("viseme_def", 1) != 0;
            }
            frame.viseme = v;
        }
        if (frame.has(2)) {
            Expression e;
            e.select1 = next_field("expression_select1", kNumExpressions - 1);
            e.intensity1 = next_field("expression_intensity1", 63);
            e.select2 = next_field("expression_select2", kNumExpressions - 1);
            e.intensity2 = next_field("expression_intensity2", 63);
            e.init_face = next_field("init_face", 1) != 0;
            e.def = next_field("expression_def", 1) != 0;
            frame.expression = e;
        }
        for (int n = 3; n <= kNumFaps; ++n) {
            if (frame.has(n)) {
                frame.values[static_cast<std::size_t>(n - 1)] = next_value(
                        "FAP " + std::to_string(n) + " (" + std::string(fap_info(n).name) + ")");
            }
        }
    }

    LineReader lines_;
    std::string source_;
    std::vector<std::string_view> tokens_;
    long long declared_frames_ = 0;
};

}  // namespace

FapParseError::FapParseError(std::string source, int line, const std::string& what_expected)
    : InputError(source + ":" + std::to_string(line) + ": " + what_expected),
      source_(std::move(source)),
      line_(line) {}

FapAnimation parse_fap(std::string_view text, const std::string& source) {
    return Parser(text, source).run();
}

FapAnimation read_fap_file(const std::filesystem::path& path) {
    return parse_fap(read_file(path, ".fap file"), path.string());
}

namespace {

std::string header_line(const FapAnimation& anim, const std::string& frame_count) {
    std::string name = anim.name.empty() ? "fapcast" : anim.name;
    for (char& c : name) {
        if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
            c = '_';
        }
    }
    return (anim.version.empty() ? "2.1" : anim.version) + " " + name + " " +
           format_number(anim.fps) + " " + frame_count + "\n";
}

void append_frame(std::string& out, const FapFrame& f) {
    for (int n = 1; n <= kNumFaps; ++n) {
        out += f.has(n) ? '1' : '0';
        out += n < kNumFaps ? ' ' : '\n';
    }
    out += std::to_string(f.frame_number);
    auto put = [&out](long long v) {
        out += ' ';
        out += std::to_string(v);
    };
    if (f.has(1)) {
        put(f.viseme.select1);
        put(f.viseme.select2);
        put(f.viseme.blend);
        put(f.viseme.def ? 1 : 0);
    }
    if (f.has(2)) {
        put(f.expression.select1);
        put(f.expression.intensity1);
        put(f.expression.select2);
        put(f.expression.intensity2);
        put(f.expression.init_face ? 1 : 0);
        put(f.expression.def ? 1 : 0);
    }
    for (int n = 3; n <= kNumFaps; ++n) {
        if (f.has(n)) {
            put(f.value(n));
        }
    }
    out += '\n';
}

constexpr std::string_view kPartialMark =
        "# fapcast partial recording: the frame count below is a placeholder; "
        "fap_tool recover turns this file into a .fap\n";

}  // namespace

void check_fap_header(const FapAnimation& anim, const std::string& source) {
    if (!anim.version.empty() &&
        (anim.version.size() > kMaxVersionLength || !parse_real(anim.version))) {
        throw InputError(source + ": version '" + anim.version +
                         "' is not a number such as 2.1, which a .fap header needs");
    }
    if (!(anim.fps >= kMinFapFps && anim.fps <= kMaxFapFps)) {
        throw InputError(source + ": fps " + format_number(anim.fps) + " is outside [" +
                         format_number(kMinFapFps) + ", " + format_number(kMaxFapFps) +
                         "], which a .fap header needs");
    }
}

std::string format_fap(const FapAnimation& anim) {
    check_fap_header(anim, "cannot format a .fap animation");
    std::string out;
    out.reserve(64 + anim.frames.size() * 400);
    out += header_line(anim, std::to_string(anim.frames.size()));
    for (const FapFrame& f : anim.frames) {
        append_frame(out, f);
    }
    return out;
}

namespace {

// What a FapParseError expected, without its "source:line: ".
std::string reason_of(const FapParseError& e) {
    const std::string what = e.what();
    const std::size_t at = what.find(": ", e.source().size() + 1);
    return at == std::string::npos ? what : what.substr(at + 2);
}

}  // namespace

FapAnimation recover_fap(std::string_view text, const std::string& source,
                         std::vector<SkippedFapLine>* skipped) {
    // The header is the first line that is neither blank nor a comment; every later such line is
    // a mask or a value line. Only lines that end in a newline count (the last may be cut off).
    struct Line {
        int number;
        std::string_view text;
    };
    std::vector<Line> records;
    std::optional<Line> header_line;
    std::size_t pos = 0;
    int number = 0;
    while (pos < text.size()) {
        const std::size_t nl = text.find('\n', pos);
        if (nl == std::string_view::npos) {
            break;  // a line cut short by the crash
        }
        ++number;
        const std::string_view line = text.substr(pos, nl - pos);
        const std::size_t first = line.find_first_not_of(" \t\r");
        if (first != std::string_view::npos && line[first] != '#') {
            if (!header_line) {
                header_line = Line{number, line};
            } else {
                records.push_back({number, line});
            }
        }
        pos = nl + 1;
    }
    if (!header_line) {
        throw FapParseError(source, 1, "expected a header 'version name fps nframes' to recover");
    }
    std::string header(header_line->text);
    while (!header.empty() &&
           (header.back() == '\r' || header.back() == ' ' || header.back() == '\t')) {
        header.pop_back();
    }
    const std::size_t last_space = header.find_last_of(" \t");
    if (last_space == std::string::npos) {
        throw FapParseError(source, header_line->number,
                            "expected a header 'version name fps nframes' to recover");
    }
    header.resize(last_space + 1);
    // The header alone (no frames) must parse: without it no frame can be read.
    FapAnimation anim;
    try {
        anim = parse_fap(header + "0\n", source);
    } catch (const FapParseError& e) {
        throw FapParseError(source, header_line->number, reason_of(e));
    }
    // Frame by frame, each pair parsed on its own: a pair that does not parse loses its first
    // line and the reading resumes at the next one, so it finds the pairs again after a damaged,
    // missing or extra line.
    const std::string one = header + "1\n";
    for (std::size_t i = 0; i + 1 < records.size();) {
        try {
            FapAnimation frame = parse_fap(one + std::string(records[i].text) + "\n" +
                                                   std::string(records[i + 1].text) + "\n",
                                           source);
            FapFrame& kept = frame.frames.front();
            // The time parse_fap gives a frame: its place in the file (here: in what is kept).
            kept.timestamp_ns = static_cast<std::int64_t>(
                    std::llround(static_cast<double>(anim.frames.size()) / anim.fps * 1e9));
            anim.frames.push_back(std::move(kept));
            i += 2;
        } catch (const FapParseError& e) {
            if (skipped != nullptr) {
                const int bad = e.line() == 3 ? records[i + 1].number : records[i].number;
                skipped->push_back({records[i].number,
                                    source + ":" + std::to_string(bad) + ": " + reason_of(e)});
            }
            ++i;
        }
    }
    return anim;
}

FapAnimation recover_fap_file(const std::filesystem::path& path,
                              std::vector<SkippedFapLine>* skipped) {
    return recover_fap(read_file(path, "recording"), path.string(), skipped);
}

FapRecorder::FapRecorder(const std::filesystem::path& target, std::string name, double fps)
    : target_(target) {
    anim_.name = std::move(name);
    anim_.fps = fps;
    check_fap_header(anim_, "cannot record '" + target.string() + "'");
    if (is_stream_file(target)) {  // /dev/null, a pipe: nothing to recover from, no partial
        check_output(target, OutputKind::Stream);
        return;
    }
    partial_.emplace(target);
    partial_->stream() << kPartialMark << header_line(anim_, "0");
    flush();
}

const std::filesystem::path& FapRecorder::partial_path() const {
    return partial_ ? partial_->temp_path() : target_;
}

void FapRecorder::append(const FapFrame& frame) {
    if (partial_) {
        std::string text;
        append_frame(text, frame);
        partial_->stream() << text;
    }
    anim_.frames.push_back(frame);
    flush();
}

void FapRecorder::flush() {
    if (!partial_) {
        return;
    }
    // One write(2) per frame: what the kernel has survives a kill -9 of this process.
    partial_->stream().flush();
    if (!partial_->stream()) {
        throw InputError("cannot write '" + target_.string() + "': writing '" +
                         partial_->temp_path().string() + "' failed (disk full?)");
    }
}

void FapRecorder::finish() {
    FAP_REQUIRE(!final_, "finish() once");
    final_.emplace(target_);
    final_->stream() << format_fap(anim_);
    final_->finish();
}

void FapRecorder::commit() {
    if (!final_) {
        finish();
    }
    final_->commit();
    if (partial_) {
        partial_->abort();
    }
}

void write_fap_file(const std::filesystem::path& path, const FapAnimation& anim) {
    check_fap_header(anim, "cannot write '" + path.string() + "'");
    write_file_atomically(path, format_fap(anim));
}

}  // namespace fap
