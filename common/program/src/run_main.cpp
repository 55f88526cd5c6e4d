// SPDX-License-Identifier: MIT
// run_main: the one catch ladder every program's main() goes through.
#include "fap/program/run_main.hpp"

#include <iostream>
#include <stdexcept>
#include <string>

#include "fap/atomic_output.hpp"
#include "fap/error.hpp"
#include "fap/printable.hpp"
#include "fap/program/stop_signals.hpp"

namespace fap::program {
namespace {

int report(std::ostream& err, std::string_view program, std::string_view kind,
           std::string_view message, int code) {
    err << (std::string(program) + ": " + std::string(kind) + ": " + printable(message) + "\n")
        << std::flush;
    return code;
}

}  // namespace

void parse_command_line(CLI::App& app, int argc, const char* const* argv) {
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
        throw HelpRequested(app.help());
    } catch (const CLI::CallForAllHelp&) {
        throw HelpRequested(app.help("", CLI::AppFormatMode::All));
    } catch (const CLI::ParseError& e) {
        throw UsageError(std::string(e.what()) + " (see --help)");
    }
}

int run_main(std::string_view program, int argc, char** argv, const MainBody& body) {
    return run_main(program, argc, argv, body, std::cout, std::cerr);
}

int run_main(std::string_view program, int argc, char** argv, const MainBody& body,
             std::ostream& out, std::ostream& err) {
    try {
        const int status = body(argc, argv);
        flush_standard_output();  // `fap_tool info x.fap > /dev/full` must not exit 0
        return status;
    } catch (const HelpRequested& help) {
        out << help.text() << std::flush;
        return kExitOk;
    } catch (const Stopped& e) {  // an offline run cut short by SIGINT/SIGTERM: nothing written
        err << (std::string(program) + ": " + printable(e.what()) + "\n") << std::flush;
        return e.exit_code();
    } catch (const UsageError& e) {
        return report(err, program, "error", e.what(), kExitUsage);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) {  // --help or --version thrown past parse_command_line
            return kExitOk;
        }
        return report(err, program, "error", std::string(e.what()) + " (see --help)", kExitUsage);
    } catch (const InputError& e) {
        return report(err, program, "error", e.what(), kExitError);
    } catch (const std::logic_error& e) {
        return report(err, program, "internal error", e.what(), kExitError);
    } catch (const std::exception& e) {
        if (const int signal = stop_signal(); signal != 0) {
            // A failure after the stop request (a read the signal cut short): the stop, with it.
            err << (std::string(program) + ": stopped by " + signal_name(signal) +
                    ": nothing written (" + printable(e.what()) + ")\n")
                << std::flush;
            return stopped_exit_code(signal);
        }
        return report(err, program, "error", e.what(), kExitError);
    } catch (...) {
        return report(err, program, "internal error", "an exception of unknown type", kExitError);
    }
}

}  // namespace fap::program
