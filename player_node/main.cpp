// SPDX-License-Identifier: MIT
// player_node: renders MPEG-4 FAP animation headless (see player/player_app.hpp, docs/player.md).
#include <exception>
#include <iostream>

#include "fap/error.hpp"
#include "fap/program/log.hpp"
#include "fap/program/stop_signals.hpp"
#include "player/offscreen_renderer.hpp"
#include "player/player_app.hpp"

int main(int argc, char** argv) {
    try {
        const player::PlayerOptions options = player::parse_player_options(argc, argv);
        if (!options.help.empty()) {
            std::cout << options.help;
            return 0;
        }
        const fap::program::Log log("player_node", options.log_level);
        const player::RenderStats stats =
                player::run_player(options, log, player::make_offscreen_renderer);
        if (stats.frames > 0) {
            FAP_LOG(log, Info,
                         stats.frames << " frames -> " << options.out.string() << " (render "
                                      << stats.render_ms_median << " ms/frame median, " << stats.fps
                                      << " frames/s overall)");
        }
        return stats.nothing_arrived ? player::kExitNothingArrived : 0;
    } catch (const fap::program::Stopped& e) {  // an offline render cut short: nothing written
        std::cerr << "player_node: " << e.what() << "\n";
        return e.exit_code();
    } catch (const fap::UsageError& e) {
        std::cerr << "player_node: error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "player_node: error: " << e.what() << "\n";
        return 1;
    }
}
