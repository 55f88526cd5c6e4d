// SPDX-License-Identifier: MIT
// player_node: renders MPEG-4 FAP animation headless (see player/player_app.hpp, docs/player.md).
#include <string>

#include "fap/program/log.hpp"
#include "fap/program/run_main.hpp"
#include "player/offscreen_renderer.hpp"
#include "player/player_app.hpp"

int main(int argc, char** argv) {
    return fap::program::run_main("player_node", argc, argv, [](int n, char** args) {
        const player::PlayerOptions options = player::parse_player_options(n, args);
        if (!options.help.empty()) {
            throw fap::program::HelpRequested(options.help);
        }
        const fap::program::Log log("player_node", options.log_level);
        const player::RenderStats stats =
                player::run_player(options, log, player::make_offscreen_renderer);
        if (stats.frames > 0) {
            FAP_LOG(log, Info,
                    stats.frames << " frames -> "
                                 << (options.out == "-"    ? std::string("standard output")
                                     : options.out.empty() ? std::string("HTTP")
                                                           : options.out.string())
                                 << " (render " << stats.render_ms_median << " ms/frame median, "
                                 << stats.fps << " frames/s overall)");
        }
        return stats.nothing_arrived ? player::kExitNothingArrived : 0;
    });
}
