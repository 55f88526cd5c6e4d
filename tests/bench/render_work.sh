#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The work of a player frame (deform, draw, BGR readback; 640x480, no MSAA, one core) in
# instructions, counted by callgrind over render_work's frames, llvmpipe's JIT-compiled shaders
# included. Deterministic to the instruction, so two builds compare where this VM's clock drifts
# by more than the change (the same clone frames took 4.6 to 9 ms within minutes). It is a count
# of work, not a time: memory stalls and gathers cost more than their share; bench_render stays
# the frame-rate figure.
# Usage: tests/bench/render_work.sh BUILD_DIR [FRAMES]   (default 20 frames a scene; 1.5-2 minutes
# a scene, most of it building the clone under valgrind. Needs valgrind: scripts/setup.sh
# --with-valgrind; exit 77 without it.)
set -euo pipefail
build=${1:?usage: render_work.sh BUILD_DIR [FRAMES]}
frames=${2:-20}
exe=$(cd "$build" && pwd)/bin/render_work
[ -x "$exe" ] || { echo "render_work: error: $exe not built (cmake --build $build --target render_work)" >&2; exit 1; }
command -v valgrind >/dev/null || {
  echo "render_work: skipped: valgrind is not installed (scripts/setup.sh --with-valgrind)" >&2
  exit 77
}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "# instructions a frame over $frames frames, 640x480, no MSAA, LP_NUM_THREADS=0 ($(git -C "$(dirname "$0")" rev-parse --short HEAD 2>/dev/null || echo '?'))"
for scene in built-in clone; do
  args=(--frames "$frames")
  [ "$scene" = clone ] && args+=(--clone)
  rc=0
  LP_NUM_THREADS=0 MESA_SHADER_CACHE_DISABLE=true valgrind --tool=callgrind --smc-check=all \
    --toggle-collect='*draw_frames*' --callgrind-out-file="$work/callgrind.out" \
    "$exe" "${args[@]}" >"$work/out" 2>"$work/log" || rc=$?
  if [ "$rc" -eq 77 ]; then
    echo "$scene: skipped ($(grep -m1 skipped "$work/log" || echo 'no data'))"
    continue
  fi
  [ "$rc" -eq 0 ] || { echo "render_work: error: $scene exited $rc:" >&2; tail -5 "$work/log" >&2; exit 1; }
  ir=$(sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$work/log")
  [ -n "$ir" ] || { echo "render_work: error: no instruction count in callgrind's log" >&2; exit 1; }
  echo "$scene: $((ir / frames)) instructions a frame ($(cat "$work/out"))"
done
