#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Closed loop on head pose: a synthetic animation of known truth (head yaw up to 20 degrees,
# pitch up to 12, roll up to 8, jaw openings, the eyes fixed in the head; tools/eval/head_pose_fap)
# is rendered on the clone and tracked back (tools/eval/closed_loop.sh, the tracker told the render's
# focal length), and the recovered FAPs must meet: head pitch 48 and yaw 49 r >= 0.9 and mean
# error <= 3 degrees, roll 50 r >= 0.95, eyeball yaw 23/24 mean error <= 3 degrees, and open_jaw 3
# r >= 0.8 while the head moves level or raised (pitched down by 5 degrees at most). open_jaw over
# the frames pitched further down is printed, not required: the tracker's known weakness
# (docs/tracker.md, head pose). With GLANCES=1 the eyes glance in the head while it moves (eyeball
# yaw +-15 degrees, pitch +-10, on periods of their own), and the eyeball FAPs 23-26 must meet r >= 0.8
# and mean error <= 4 degrees instead (EYE_PITCH=0: only the yaw, 23 and 24; the pitch is printed).
# Exit 3 when one misses.
# Usage: tools/eval/closed_loop_head_pose.sh [OUT_DIR]
# env: BUILD_DIR=build, CLIP=video (default: scripts/fetch_media.sh's; a CLIP that does not exist
# exits 77, skipped), SIZE=640x480, FRAMES=200, GLANCES=0, EYE_PITCH=1
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-out/closed_loop_head_pose}
bin=${BUILD_DIR:-build}/bin
[ -x "$bin/head_pose_fap" ] || { echo "closed_loop_head_pose: error: $bin/head_pose_fap is missing (build first)" >&2; exit 1; }
if [ -n "${CLIP:-}" ] && [ ! -f "$CLIP" ]; then
  echo "closed_loop_head_pose: skipped: no clip '$CLIP'" >&2
  exit 77
fi
mkdir -p "$out"
deg=1745.33  # AU per degree (1e-5 rad)
max_err=$(awk -v d=$deg 'BEGIN { printf "%.0f", 3 * d }')
if [ "${GLANCES:-0}" = 1 ]; then
  "$bin/head_pose_fap" "$out/head_pose.fap" --frames "${FRAMES:-200}" --eye-yaw 15 --eye-pitch 10
  eye_err=$(awk -v d=$deg 'BEGIN { printf "%.0f", 4 * d }')
  eyes=""
  required=(23 24 25 26)
  [ "${EYE_PITCH:-1}" = 0 ] && required=(23 24)
  for f in "${required[@]}"; do eyes="$eyes --require $f:corr>=0.8 --require $f:mae<=$eye_err"; done
else
  "$bin/head_pose_fap" "$out/head_pose.fap" --frames "${FRAMES:-200}"
  eyes="--require 23:mae<=$max_err --require 24:mae<=$max_err"
fi
rc=0
COMPARE_ARGS="--require 48:corr>=0.9 --require 49:corr>=0.9 --require 48:mae<=$max_err \
--require 49:mae<=$max_err --require 50:corr>=0.95 $eyes" \
  SIZE=${SIZE:-640x480} tools/eval/closed_loop.sh "$out/head_pose.fap" "$out" || rc=$?
[ "$rc" -eq 0 ] || [ "$rc" -eq 3 ] || exit "$rc"
level=$(awk -v d=$deg 'BEGIN { printf "%.0f", 5 * d }')
jaw() {  # jaw NAME WHERE [compare_fap args]: open_jaw over the frames WHERE selects
  local name=$1 where=$2 r=0
  shift 2
  "$bin/compare_fap" "$out/head_pose.fap" "$out/recovered.fap" --baseline-first --per-fap \
    --where "$where" --json "$out/compare_$name.json" "$@" >"$out/compare_$name.txt" || r=$?
  grep -E '^[0-9]+ of them|^  fap  3 |^(ok|FAIL)' "$out/compare_$name.txt" || true
  return "$r"
}
echo "closed_loop_head_pose: open_jaw with the head level or raised (pitch <= 5 degrees):"
jaw level "48<=$level" --require "3:corr>=0.8" || { r=$?; [ "$r" -eq 3 ] || exit "$r"; rc=3; }
echo "closed_loop_head_pose: open_jaw with the head pitched down further (printed, not required):"
jaw down "48>=$((level + 1))"
exit "$rc"
