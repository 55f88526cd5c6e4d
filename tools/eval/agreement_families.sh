#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Other people under the robustness families, where there is no ground truth: each family's
# drawn copies of CLIP (degrade_video --family F --seed SEED --draw N) tracked with
# `tracker_node --auto-init`, and the tracker's pupils, lip corners and inner-lip gap compared with
# dlib's 68 points on the clean clip, frame by frame (compare_dlib; dlib_points once, cached in
# OUT_DIR). Per family the worst draw and the p90 over the draws (pupils defined: the lowest and
# the value 90 % of the draws reach). An agreement, not an accuracy. Needs dlib (77 without it).
# Usage: tools/eval/agreement_families.sh CLIP OUT_DIR FAMILY...   (FAMILY clean: the clip itself)
# env: BUILD_DIR=build, DRAWS=8, SEED=7, MAX_FRAMES=0 (all)
set -euo pipefail
cd "$(dirname "$0")/../.."
[ $# -ge 3 ] || { echo "usage: $0 CLIP OUT_DIR FAMILY..." >&2; exit 2; }
clip=$1 out=$2; shift 2
bin=${BUILD_DIR:-build}/bin draws=${DRAWS:-8} seed=${SEED:-7} max=${MAX_FRAMES:-0}
[ -f "$clip" ] || { echo "agreement_families: error: no clip '$clip'" >&2; exit 1; }
for b in dlib_points compare_dlib degrade_video tracker_node; do
  [ -x "$bin/$b" ] || { echo "agreement_families: skipped: $bin/$b is not built (dlib_points needs dlib)" >&2; exit 77; }
done
mkdir -p "$out"
[ -s "$out/dlib.txt" ] || "$bin/dlib_points" "$clip" "$out/dlib.txt" --max-frames "$max" > /dev/null
# figure value of one compare_dlib table row: pupils / lip corners / inner-lip gap median
fig() { awk -F'|' -v r="$2" '$2 ~ r {gsub(/ /, "", $3); print $3}' "$1"; }
echo "| family (seed $seed, $draws draws) | pupils worst / p90 | lip corners worst / p90 | inner-lip gap worst / p90 | pupils defined lowest / p90 |"
echo "|---|---|---|---|---|"
for fam in "$@"; do
  : > "$out/$fam.rows"
  for ((d = 0; d < draws; d++)); do
    frames=$out/frames
    rm -rf "$frames"
    if [ "$fam" = clean ]; then  # the baseline: the clip itself, once
      [ "$d" -eq 0 ] || break
      "$bin/degrade_video" "$clip" "$frames" --condition clean --max-frames "$max" > "$out/$fam.$d.draw.txt"
    else
      "$bin/degrade_video" "$clip" "$frames" --family "$fam" --seed "$seed" --draw "$d" --max-frames "$max" > "$out/$fam.$d.draw.txt"
    fi
    "$bin/tracker_node" --input "$frames" --auto-init --track-out "$out/$fam.$d.csv" --log-level error
    "$bin/compare_dlib" "$out/$fam.$d.csv" "$out/dlib.txt" > "$out/$fam.$d.txt"
    defined=$(sed -n 's/.*pupils defined \([0-9.]*\) %.*/\1/p' "$out/$fam.$d.txt")
    echo "$(fig "$out/$fam.$d.txt" ' pupils ') $(fig "$out/$fam.$d.txt" 'lip corners') $(fig "$out/$fam.$d.txt" 'inner-lip gap') $defined" >> "$out/$fam.rows"
  done
  rm -rf "$out/frames"
  # worst and p90 (nearest rank, as eval_robustness): errors from the top, coverage from the bottom
  awk -v fam="$fam" '
    { for (c = 1; c <= 4; ++c) v[c, NR] = $c } END {
      n = NR; k = int(0.9 * (n - 1) + 0.5) + 1
      line = "| " fam
      for (c = 1; c <= 4; ++c) {
        for (i = 1; i <= n; ++i) s[i] = v[c, i]
        for (i = 1; i <= n; ++i) for (j = i + 1; j <= n; ++j) if (s[j] < s[i]) { t = s[i]; s[i] = s[j]; s[j] = t }
        if (c < 4) line = line sprintf(" | %.3f / %.3f", s[n], s[k])
        else line = line sprintf(" | %.1f / %.1f %%", s[1], s[n + 1 - k])
      }
      print line " |"
    }' "$out/$fam.rows"
done
