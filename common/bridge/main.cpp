// SPDX-License-Identifier: MIT
// fap_bridge: FAPs (.fap file or DDS) -> VMC over OSC; VMC -> FAPs (DDS or .fap file).
#include "bridge/bridge_app.hpp"
#include "fap/program/log.hpp"
#include "fap/program/run_main.hpp"
#include "fap/program/stop_signals.hpp"

int main(int argc, char** argv) {
    return fap::program::run_main("fap_bridge", argc, argv, [](int n, char** args) {
        const bridge::BridgeOptions options = bridge::parse_bridge_options(n, args);
        if (options.help) {
            throw fap::program::HelpRequested(*options.help);
        }
        const fap::program::StopOnSignals stop_on_signals;
        const fap::program::Log log("fap_bridge", options.log_level);
        bridge::run_bridge(options, log);
        return 0;
    });
}
