// SPDX-License-Identifier: MIT
// Runs a shell command line for a CLI test: its exit status and its stdout + stderr.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace fap::testing {

struct CommandResult {
    int status = -1;  ///< exit status; -1 when the command could not run or was killed
    std::string output;
};

inline CommandResult run_command(const std::string& command_line) {
    CommandResult r;
    FILE* pipe = popen((command_line + " 2>&1").c_str(), "r");
    if (!pipe) {
        return r;
    }
    char buf[4096];
    while (std::fgets(buf, sizeof buf, pipe)) {
        r.output += buf;
    }
    const int st = pclose(pipe);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

}  // namespace fap::testing
