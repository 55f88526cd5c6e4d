// SPDX-License-Identifier: MIT
// tracker_node: video of a face -> MPEG-4 FAPs (.fap file, CSV track, overlay, loopback DDS);
// a .fap file -> DDS (replay).
#include "fap/program/log.hpp"
#include "fap/program/run_main.hpp"
#include "fap/program/stop_signals.hpp"
#include "tracker_app/run_tracker.hpp"
#include "tracker_app/tracker_options.hpp"

int main(int argc, char** argv) {
    return fap::program::run_main("tracker_node", argc, argv, [](int n, char** args) {
        const tracker::app::TrackerNodeOptions options =
                tracker::app::parse_tracker_options(n, args);
        if (options.help) {
            throw fap::program::HelpRequested(*options.help);
        }
        const fap::program::StopOnSignals stop_on_signals;
        const fap::program::Log log("tracker_node", options.log_level);
        if (tracker::app::is_fap_input(options.input)) {
            tracker::app::run_replay(options, log);
        } else {
            tracker::app::run_tracker(options, log);
        }
        return 0;
    });
}
