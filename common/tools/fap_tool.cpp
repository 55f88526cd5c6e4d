// SPDX-License-Identifier: MIT
// fap_tool: inspect, convert, code and plot MPEG-4 .fap animations from the command line.
#include <exception>
#include <iostream>

#include "fap/error.hpp"
#include "fap/program/stop_signals.hpp"
#include "fap_tool_commands.hpp"

int main(int argc, char** argv) {
    CLI::App app{"fap_tool: inspect, convert, code and plot MPEG-4 facial animation (.fap) files"};
    app.require_subcommand(1);
    fap::tool::Runner run;
    fap::tool::add_info_command(app, run);
    fap::tool::add_codec_commands(app, run);
    fap::tool::add_plot_command(app, run);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "fap_tool: usage error: " << e.what() << "\n(run fap_tool --help)\n";
        return 2;
    }
    // SIGINT/SIGTERM: a command finishes the output it is writing (each output is written
    // whole, then renamed), or, stopped before it, writes nothing and exits 128 + the signal.
    const fap::program::StopOnSignals stop_on_signals;
    try {
        return run();
    } catch (const fap::program::Stopped& e) {
        std::cerr << "fap_tool: " << e.what() << "\n";
        return e.exit_code();
    } catch (const fap::UsageError& e) {
        std::cerr << "fap_tool: usage error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        if (const int signal = fap::program::stop_signal(); signal != 0) {
            // A failure after the stop request (a read the signal cut short): the stop, with it.
            std::cerr << "fap_tool: stopped by " << fap::program::signal_name(signal)
                      << ": nothing written (" << e.what() << ")\n";
            return fap::program::stopped_exit_code(signal);
        }
        std::cerr << "fap_tool: error: " << e.what() << "\n";
        return 1;
    }
}
