#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Closed loop: render a real .fap on the clone with player_node, track the render with
# tracker_node, and compare the recovered FAPs with the file's (per group: correlation, MAE).
# Usage: tools/eval/closed_loop.sh FAP_FILE [OUT_DIR]     (env: BUILD_DIR=build, SIZE=360x288)
# The clone's face comes from frame 0 of the demo clip (scripts/fetch_media.sh; CLIP=FILE uses
# that video instead). COMPARE_ARGS are passed to compare_fap (e.g. its --require checks, whose
# miss makes this script exit 3); PLAYER_ARGS are passed to player_node (e.g. --full-mesh).
# The tracker is told the render's focal length (player_node's camera_focal_px), as a sender whose
# camera is known; FOCAL=0 gives it its default instead (the frame's width, a webcam's).
set -euo pipefail
cd "$(dirname "$0")/../.."

fap=${1:?usage: tools/eval/closed_loop.sh FAP_FILE [OUT_DIR]}
out=${2:-out/closed_loop}
bin=${BUILD_DIR:-build}/bin
[ -f "$fap" ] || { echo "closed_loop: error: no .fap file '$fap'" >&2; exit 2; }
for exe in tracker_node player_node compare_fap; do
  [ -x "$bin/$exe" ] || { echo "closed_loop: error: $bin/$exe is missing (build first)" >&2; exit 1; }
done
mkdir -p "$out"
clip=${CLIP:-$(scripts/fetch_media.sh)}
[ -f "$clip" ] || { echo "closed_loop: error: no clip '$clip'" >&2; exit 2; }

# 1. The clone texture: the clip's first frame and its feature points.
"$bin/tracker_node" --input "$clip" --auto-init --max-frames 1 --points-out "$out/face.json" \
  --log-level warn
# 2. Render the reference animation on the clone.
"$bin/player_node" --fap "$fap" --out "$out/render.mp4" --size "${SIZE:-360x288}" \
  --texture "$out/face_neutral.png" --texture-points "$out/face.json" --no-progress \
  --stats-json "$out/render_stats.json" ${PLAYER_ARGS:-}
focal=$(sed -n 's/.*"camera_focal_px": *\([0-9.]*\).*/\1/p' "$out/render_stats.json")
[ -n "$focal" ] || { echo "closed_loop: error: no camera_focal_px in $out/render_stats.json" >&2; exit 1; }
# 3. Track the render; its first frame is the tracker's neutral.
"$bin/tracker_node" --input "$out/render.mp4" --auto-init --focal "${FOCAL:-$focal}" \
  --fap-out "$out/recovered.fap" \
  --track-out "$out/recovered.csv" --overlay "$out/render_overlay.mp4" --log-level warn
# 4. Compare, with each file's first frame as its baseline.
"$bin/compare_fap" "$fap" "$out/recovered.fap" --baseline-first --per-fap \
  --json "$out/compare.json" ${COMPARE_ARGS:-} | tee "$out/compare.txt"
echo "closed_loop: outputs in $out/"
