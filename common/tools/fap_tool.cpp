// SPDX-License-Identifier: MIT
// fap_tool: inspect, convert, code and plot MPEG-4 .fap animations from the command line.
#include "fap/program/run_main.hpp"
#include "fap/program/stop_signals.hpp"
#include "fap_tool_commands.hpp"

int main(int argc, char** argv) {
    return fap::program::run_main("fap_tool", argc, argv, [](int n, char** args) {
        CLI::App app{
                "fap_tool: inspect, convert, code and plot MPEG-4 facial animation (.fap) files"};
        app.require_subcommand(1);
        fap::tool::Runner run;
        fap::tool::add_info_command(app, run);
        fap::tool::add_codec_commands(app, run);
        fap::tool::add_plot_command(app, run);
        fap::program::parse_command_line(app, n, args);
        // SIGINT/SIGTERM: a command finishes the output it is writing (each output is written
        // whole, then renamed), or, stopped before it, writes nothing and exits 128 + the signal.
        const fap::program::StopOnSignals stop_on_signals;
        return run();
    });
}
