// SPDX-License-Identifier: MIT
// The nodes' levelled stderr logger: startup config, interval stats, warnings.
#pragma once

#include <iosfwd>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

namespace fap::program {

/// Most to least severe; a Log at level L prints L and everything above it.
enum class LogLevel { Error, Warn, Info, Debug };

/// "error", "warn", "info", "debug".
[[nodiscard]] const char* to_string(LogLevel level);
/// The level of one of those names; std::nullopt for anything else.
[[nodiscard]] std::optional<LogLevel> log_level_named(std::string_view name);

/// Writes messages at or above its level as "<program>: <level>: <message>" lines (to stderr
/// unless told otherwise). `out` must outlive the Log.
class Log {
public:
    explicit Log(std::string program, LogLevel level = LogLevel::Info);
    Log(std::string program, LogLevel level, std::ostream& out);

    [[nodiscard]] bool enabled(LogLevel level) const {
        return static_cast<int>(level) <= static_cast<int>(level_);
    }
    void write(LogLevel level, const std::string& message) const;

private:
    std::string program_;
    LogLevel level_;
    std::ostream* out_;
};

}  // namespace fap::program

/// FAP_LOG(log, Info, "frames " << n): the stream is only built when the level is on.
#define FAP_LOG(log, lvl, expr)                                                 \
    do {                                                                        \
        if ((log).enabled(::fap::program::LogLevel::lvl)) {                     \
            std::ostringstream fap_node_log_os_;                                \
            fap_node_log_os_ << expr;                                           \
            (log).write(::fap::program::LogLevel::lvl, fap_node_log_os_.str()); \
        }                                                                       \
    } while (false)
