// SPDX-License-Identifier: MIT
// Subcommands of fap_tool; each registers itself on the app and sets `run` when it is chosen.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace fap::tool {

using Runner = std::function<int()>;

/// `fap_tool info FILE.fap`: JSON summary of an animation.
void add_info_command(CLI::App& app, Runner& run);
/// `fap_tool encode|decode|recover|bitrate`: the FAP coder and recovery (fap_tool_codec.cpp).
void add_codec_commands(CLI::App& app, Runner& run);
/// `fap_tool plot FILE.fap... --faps 3,19 --out plot.png`: FAP curves into a PNG
/// (fap_tool_plot.cpp).
void add_plot_command(CLI::App& app, Runner& run);

}  // namespace fap::tool
