#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The head-pose reference on franck, checked for what it must satisfy itself (frame 0 is zero,
# every angle within 45 degrees, frame noise <= 0.5 degrees per axis, 99 % of the frames fitted;
# tools/eval/pose_reference --check), then the tracker's FAPs 48-50 (tracker_node --auto-init on
# franck.webm) against it on frames 0-2499 and 2500-4997: r, mean error, bias, the longest held
# stretch. The tracker's figures are printed, not required. Exit 3 when the reference misses.
# Usage: tools/eval/pose_reference_franck.sh [OUT_DIR]
# env: BUILD_DIR=build, SHARED_DATA=../shared/data (no annotation or clip there exits 77, skipped)
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-out/pose_reference_franck}
bin=${BUILD_DIR:-build}/bin
data=${SHARED_DATA:-../shared/data}
gt=$data/talking_face_gt/franck_gt68_webm360.txt
clip=$data/video/franck.webm
for f in "$gt" "$clip"; do
  [ -f "$f" ] || { echo "pose_reference_franck: skipped: no '$f'" >&2; exit 77; }
done
for b in pose_reference tracker_node; do
  [ -x "$bin/$b" ] || { echo "pose_reference_franck: error: $bin/$b is missing (build first)" >&2; exit 1; }
done
mkdir -p "$out"
"$bin/tracker_node" --input "$clip" --auto-init --fap-out "$out/tracker.fap" --log-level warn
"$bin/pose_reference" "$gt" --check --csv "$out/reference.csv" --fap "$out/tracker.fap" \
  --frames 0-2499 --frames 2500-4997 | tee "$out/figures.md"
