// SPDX-License-Identifier: MIT
// Log: each message goes out as one whole line, so two threads' lines do not mix mid-line.
#include "fap/program/log.hpp"

#include <iostream>
#include <utility>

#include "fap/printable.hpp"

namespace fap::program {

const char* to_string(LogLevel level) {
    switch (level) {
        case LogLevel::Error:
            return "error";
        case LogLevel::Warn:
            return "warn";
        case LogLevel::Info:
            return "info";
        case LogLevel::Debug:
            return "debug";
    }
    return "info";
}

std::optional<LogLevel> log_level_named(std::string_view name) {
    for (const LogLevel l : {LogLevel::Error, LogLevel::Warn, LogLevel::Info, LogLevel::Debug}) {
        if (name == to_string(l)) {
            return l;
        }
    }
    return std::nullopt;
}

Log::Log(std::string program, LogLevel level) : Log(std::move(program), level, std::cerr) {}

Log::Log(std::string program, LogLevel level, std::ostream& out)
    : program_(std::move(program)), level_(level), out_(&out) {}

void Log::write(LogLevel level, const std::string& message) const {
    if (enabled(level)) {
        *out_ << (program_ + ": " + to_string(level) + ": " + printable(message) + "\n")
              << std::flush;
    }
}

}  // namespace fap::program
