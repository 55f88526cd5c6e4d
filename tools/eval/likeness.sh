#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# How much the neutral clone looks like the person: the clip's first frame is the photo
# (tracker_node --points-out), the clone is rendered frontally and neutral by player_node, and
# eval_likeness (dlib's 68 landmarks; built only with scripts/setup.sh --with-dlib) measures the
# shape residual (IOD) and the inner-face NCC against the photo. Exit 3 when the shape residual
# is above MAX_SHAPE or the NCC below MIN_NCC, 77 (skipped) without the clip or eval_likeness.
# Usage: tools/eval/likeness.sh CLIP [OUT_DIR]   (env: BUILD_DIR=build, SIZE=640x480,
# MAX_SHAPE=0.035, MIN_NCC=0.85)
set -euo pipefail
cd "$(dirname "$0")/../.."
clip=${1:?usage: tools/eval/likeness.sh CLIP [OUT_DIR]}
out=${2:-out/likeness}
bin=${BUILD_DIR:-build}/bin
[ -f "$clip" ] || { echo "likeness: skipped: no clip '$clip'" >&2; exit 77; }
[ -x "$bin/eval_likeness" ] || { echo "likeness: skipped: no $bin/eval_likeness (needs dlib)" >&2; exit 77; }
mkdir -p "$out"
"$bin/tracker_node" --input "$clip" --auto-init --max-frames 1 --points-out "$out/face.json" \
  --log-level warn
# One neutral frame: every FAP unmasked.
{ echo "2.1 neutral 25 1"; printf '0 %.0s' $(seq 68); echo; echo 0; } > "$out/neutral.fap"
rm -rf "$out/neutral"
"$bin/player_node" --fap "$out/neutral.fap" --out "$out/neutral" --size "${SIZE:-640x480}" \
  --texture "$out/face_neutral.png" --texture-points "$out/face.json" --no-progress \
  --log-level warn
"$bin/eval_likeness" "$out/face_neutral.png" "$out/neutral/frame_00000.png" \
  --max-shape "${MAX_SHAPE:-0.035}" --min-ncc "${MIN_NCC:-0.85}" --overlay "$out/overlay.png" \
  | tee "$out/likeness.json"
