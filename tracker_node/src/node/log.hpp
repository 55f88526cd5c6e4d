// SPDX-License-Identifier: MIT
// A tiny stderr logger for tracker_node (startup config, interval stats, warnings).
#pragma once

#include <iostream>
#include <sstream>

#include "node/tracker_options.hpp"

namespace tracker::node {

/// Messages at or above `level` go to stderr prefixed "tracker_node: <level>: ".
class Log {
public:
    explicit Log(LogLevel level = LogLevel::Info) : level_(level) {}
    [[nodiscard]] bool enabled(LogLevel l) const {
        return static_cast<int>(l) <= static_cast<int>(level_);
    }
    void write(LogLevel l, const std::string& msg) const {
        if (enabled(l)) {
            std::cerr << "tracker_node: " << to_string(l) << ": " << msg << '\n';
        }
    }

private:
    LogLevel level_;
};

}  // namespace tracker::node

/// FAP_NODE_LOG(log, Info, "frames " << n): the stream is only built when the level is on.
#define FAP_NODE_LOG(log, lvl, expr)                                             \
    do {                                                                         \
        if ((log).enabled(::tracker::node::LogLevel::lvl)) {                     \
            std::ostringstream fap_node_log_os_;                                 \
            fap_node_log_os_ << expr;                                            \
            (log).write(::tracker::node::LogLevel::lvl, fap_node_log_os_.str()); \
        }                                                                        \
    } while (false)
