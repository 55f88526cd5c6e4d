// SPDX-License-Identifier: MIT
// fap_bridge: FAPs (a .fap file or DDS) -> VMC over OSC for the avatar apps, and VMC -> FAPs
// (DDS like a tracker, or a .fap file).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "fap/program/log.hpp"

namespace bridge {

struct BridgeOptions {
    std::optional<std::string> help;  ///< set by --help: the text to print
    fap::program::LogLevel log_level = fap::program::LogLevel::Info;
    // FAPs -> VMC
    std::string fap;      ///< --fap FILE; empty: DDS
    std::string face_id;  ///< DDS face to follow (empty: the first that arrives) / to publish
    std::string to = "127.0.0.1";
    int vmc_port = 39539;
    std::string names = "vrm0";
    double speed = 1;
    bool reliable = false;
    bool exit_when_gone = false;  ///< --on-gone exit: end the run when the followed face goes
    // VMC -> FAPs
    int from_vmc = 0;  ///< 0: the FAPs -> VMC direction
    std::string listen = "127.0.0.1";
    bool publish = false;
    std::string fap_out;
    double fps = 25;
    bool raw_wire = false;
    int wait_readers = 0;
    // both
    std::int64_t max_frames = 0;  ///< 0: no limit
    double duration_s = 0;        ///< 0: no limit
    int domain = 0;
    std::string dds_config;
    std::string secure_dir;
};

/// Parses and checks the command line; throws fap::UsageError naming the flag and value.
[[nodiscard]] BridgeOptions parse_bridge_options(int argc, const char* const* argv);

/// Runs the direction the options ask for until the input ends, --max-frames / --duration, or a
/// stop signal; the outputs are committed at the end. Throws fap::InputError for bad input.
void run_bridge(const BridgeOptions& o, const fap::program::Log& log);

}  // namespace bridge
