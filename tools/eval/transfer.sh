#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The end-to-end transfer harness on a stretch of a clip: the tracker's .fap of the clip
# (--auto-init) rendered on the person's clone (its photo and points from the clip's first frame,
# tracker_node --points-out), then eval_transfer (dlib's 68 landmarks; built only with
# scripts/setup.sh --with-dlib) on the clip against the render, its table printed. Checks only
# that the harness works: every feature has an r and a ceiling r, and the ceiling of mouth
# opening and head roll is above 0.9 (exit 3 otherwise); 77 (skipped) without the clip or
# eval_transfer.
# Usage: tools/eval/transfer.sh CLIP [OUT_DIR]   (env: BUILD_DIR=build, FRAMES=500, SIZE=360x288,
# EVERY=5; without OUT_DIR a temporary folder, removed afterwards)
set -euo pipefail
cd "$(dirname "$0")/../.."
clip=${1:?usage: tools/eval/transfer.sh CLIP [OUT_DIR]}
bin=${BUILD_DIR:-build}/bin
[ -f "$clip" ] || { echo "transfer: skipped: no clip '$clip'" >&2; exit 77; }
[ -x "$bin/eval_transfer" ] || { echo "transfer: skipped: no $bin/eval_transfer (needs dlib)" >&2; exit 77; }
if [ -n "${2:-}" ]; then
  out=$2
  mkdir -p "$out"
else
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
fi
frames=${FRAMES:-500}
"$bin/tracker_node" --input "$clip" --auto-init --max-frames 1 --points-out "$out/face.json" \
  --log-level warn
"$bin/tracker_node" --input "$clip" --auto-init --max-frames "$frames" --fap-out "$out/t.fap" \
  --log-level warn
"$bin/player_node" --fap "$out/t.fap" --out "$out/render.mp4" --size "${SIZE:-360x288}" \
  --texture "$out/face_neutral.png" --texture-points "$out/face.json" --no-progress \
  --log-level warn
"$bin/eval_transfer" "$clip" "$out/render.mp4" --every "${EVERY:-5}" --max-frames "$frames" \
  --json "$out/transfer.json" | tee "$out/transfer.txt"
# The table's rows end in: r, ceiling r, frames used.
awk 'NR > 2 {
       rows++
       if ($(NF-2) !~ /^-?[0-9.]+$/ || $(NF-1) !~ /^-?[0-9.]+$/) { print "transfer: FAIL no number for " $0; bad = 1 }
       if (($1 == "mouth" && $2 == "opening") || ($1 == "head" && $2 == "roll"))
         if ($(NF-1) + 0 <= 0.9) { print "transfer: FAIL ceiling r <= 0.9: " $0; bad = 1 }
     }
     END { if (rows != 7) { print "transfer: FAIL " rows + 0 " feature rows, expected 7"; bad = 1 }
           exit bad ? 3 : 0 }' "$out/transfer.txt"
