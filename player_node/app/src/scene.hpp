// SPDX-License-Identifier: MIT
// What player_node's offline loop (player_app.cpp) and live loop (run_live.cpp) share.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fap/atomic_output.hpp"
#include "fap/program/log.hpp"
#include "fap/run_files.hpp"
#include "player/clone.hpp"
#include "player/deformer.hpp"
#include "player/face_mesh.hpp"
#include "player/player_app.hpp"
#include "player/render_lod.hpp"
#include "player/renderer.hpp"

namespace player::detail {

using Clock = std::chrono::steady_clock;

[[nodiscard]] double ms_since(Clock::time_point t0);

/// The head, its deformer and the optional clone texture: everything a renderer is set up from.
/// In clone mode the head is the one fitted to the photo, so the deformer animates that one.
struct Scene {
    std::optional<CloneTexture> clone;
    FaceMesh head;
    Deformer deformer;
    /// What the renderer draws: the render LOD (keeping a clone's photo; the mesh's own
    /// triangles with --full-mesh), split into moving and still triangles.
    DrawLists draw_lists;

    /// Loads --model (or builds the head) and the --texture; throws fap::InputError for bad files.
    explicit Scene(const PlayerOptions& o);
    [[nodiscard]] std::unique_ptr<Renderer> make_renderer(const RendererFactory& factory, int w,
                                                          int h, int msaa) const;
};

/// Per-frame timings -> RenderStats (frames, render/frame ms, fps).
[[nodiscard]] RenderStats summarise(const std::vector<double>& render_ms,
                                    const std::vector<double>& frame_ms, double wall_s);

/// --stats-json, claimed when the run starts (a bad name fails before any frame is drawn) and
/// put in place together with the other outputs: finish() writes it to its temporary, commit()
/// renames it, so every output can be complete before any is renamed.
class StatsOutput {
public:
    explicit StatsOutput(const PlayerOptions& o);
    void finish(const RenderStats& s);
    void commit();

private:
    const PlayerOptions& options_;
    std::optional<fap::AtomicFile> file_;
};

/// The live mode of run_player (run_live.cpp); its outputs are put in place through `files`
/// (run_files(o), checked).
[[nodiscard]] RenderStats run_live(const PlayerOptions& o, const fap::program::Log& log,
                                   const RendererFactory& factory, fap::RunFiles& files);

}  // namespace player::detail
