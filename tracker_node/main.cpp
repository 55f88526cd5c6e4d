// SPDX-License-Identifier: MIT
// tracker_node: video of a face -> MPEG-4 FAPs (.fap file, CSV track, overlay, loopback DDS);
// a .fap file -> DDS (replay).
#include <exception>
#include <iostream>

#include "fap/error.hpp"
#include "fap/node/log.hpp"
#include "fap/node/stop_signals.hpp"
#include "node/run_tracker.hpp"
#include "node/tracker_options.hpp"

int main(int argc, char** argv) {
    try {
        const tracker::node::TrackerNodeOptions options =
                tracker::node::parse_tracker_options(argc, argv);
        if (options.help) {
            std::cout << *options.help;
            return 0;
        }
        const fap::node::StopOnSignals stop_on_signals;
        const fap::node::Log log("tracker_node", options.log_level);
        if (tracker::node::is_fap_input(options.input)) {
            tracker::node::run_replay(options, log);
        } else {
            tracker::node::run_tracker(options, log);
        }
        return 0;
    } catch (const fap::UsageError& e) {
        std::cerr << "tracker_node: error: " << e.what() << '\n';
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "tracker_node: error: " << e.what() << '\n';
        return 1;
    }
}
