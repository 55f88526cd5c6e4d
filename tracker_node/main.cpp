// SPDX-License-Identifier: MIT
// tracker_node: video of a face -> MPEG-4 FAPs (.fap file, CSV track, overlay, loopback DDS);
// a .fap file -> DDS (replay).
#include "fap/node/log.hpp"
#include "fap/node/run_main.hpp"
#include "fap/node/stop_signals.hpp"
#include "node/run_tracker.hpp"
#include "node/tracker_options.hpp"

int main(int argc, char** argv) {
    return fap::node::run_main("tracker_node", argc, argv, [](int n, char** args) {
        const tracker::node::TrackerNodeOptions options =
                tracker::node::parse_tracker_options(n, args);
        if (options.help) {
            throw fap::node::HelpRequested(*options.help);
        }
        const fap::node::StopOnSignals stop_on_signals;
        const fap::node::Log log("tracker_node", options.log_level);
        if (tracker::node::is_fap_input(options.input)) {
            tracker::node::run_replay(options, log);
        } else {
            tracker::node::run_tracker(options, log);
        }
        return 0;
    });
}
