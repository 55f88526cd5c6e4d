// SPDX-License-Identifier: MIT
// fap_tool: inspect, convert, code and plot MPEG-4 .fap animations from the command line.
#include <exception>
#include <iostream>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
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
    try {
        const int status = run();
        fap::flush_standard_output();  // `fap_tool info x.fap > /dev/full` must not exit 0
        return status;
    } catch (const fap::UsageError& e) {
        std::cerr << "fap_tool: usage error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "fap_tool: error: " << e.what() << "\n";
        return 1;
    }
}
