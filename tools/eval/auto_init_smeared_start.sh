#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# tracker_node --auto-init on a video whose first frames are a smear: franck's first 30 frames
# through a constant-rate H.264 encoder that starves its first I-frame (eval_robustness --families
# h264 --seed 7, draw 3: 38 kbit/s). auto_init on frame 0 takes an eye corner for a pupil there
# (the old tracker_node tracked 16 px beside the eyes); AutoInitPicker starts on a later frame.
# Checks: the first frames are reported lost (so the outputs still begin at frame 0), tracking
# has started by frame 20, and the subject's left pupil (fp 3.5) on frames 20-29 lies within
# 0.1 IOD of the ground truth.
# Usage: tools/eval/auto_init_smeared_start.sh [OUT_DIR]; env BUILD_DIR=build, SHARED_DATA=../shared/data
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${BUILD_DIR:-build}/bin
data=${SHARED_DATA:-../shared/data}
video=$data/video/franck.webm
gt=$data/talking_face_gt/franck_gt68_webm360.txt
if [ ! -f "$video" ] || [ ! -f "$gt" ]; then
  echo "auto_init_smeared_start: skipped: no franck data under '$data'" >&2
  exit 77
fi
out=${1:-$(mktemp -d)}
rm -rf "$out/frames"
mkdir -p "$out"
"$bin/degrade_video" "$video" "$out/frames" --family h264 --seed 7 --draw 3 --max-frames 30
"$bin/tracker_node" -i "$out/frames" --auto-init --track-out "$out/track.csv"
# track.csv: frame,state,confidence,fp3_5_x,fp3_5_y,...; GT line: frame x0 y0 ... x67 y67
# (point 36 the subject's left pupil, 31 the right).
awk -F'[, ]' '
  FNR == NR { if ($0 !~ /^#/ && $1 < 30) { gx[$1] = $74; gy[$1] = $75; iod[$1] = sqrt(($74 - $64)^2 + ($75 - $65)^2) } next }
  FNR == 1 { next }
  { f = $1
    if (f == 0 && $2 != "lost") { print "frame 0: " $2 ", expected lost (a smear)"; bad = 1 }
    if (f < 20 || f >= 30) next
    if ($2 == "lost" || $4 == "") { print "frame " f ": " $2 ", no left pupil"; bad = 1; next }
    e = sqrt(($4 - gx[f])^2 + ($5 - gy[f])^2) / iod[f]
    printf "frame %d: left pupil %.1f,%.1f, GT %.1f,%.1f: %.3f IOD\n", f, $4, $5, gx[f], gy[f], e
    if (e > 0.1) bad = 1 }
  END { exit bad ? 3 : 0 }' "$gt" "$out/track.csv"
echo "auto_init_smeared_start: ok"
