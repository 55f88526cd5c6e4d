#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# End-to-end demo: set up and build, fetch the talking-face clip, track it into FAPs, render the
# sender's clone with player_node, and leave everything under out/.
# Usage: scripts/demo.sh [--frames N] [--out DIR] [--no-setup]
#   --frames N   track only the first N frames (a quick run); default: the whole clip (4998)
#   --out DIR    output folder (default out)
#   --no-setup   skip scripts/setup.sh (packages installed, build/ already built)
# env: BUILD_DIR (default build), as for scripts/setup.sh
set -euo pipefail
cd "$(dirname "$0")/.."

frames=0
out=out
setup=1
while (($#)); do
  case "$1" in
    --frames) [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || { echo "demo: error: --frames needs a number >= 1, got '${2:-}'" >&2; exit 2; }
              frames=$2; shift 2 ;;
    --out) [ -n "${2:-}" ] || { echo "demo: error: --out needs a folder" >&2; exit 2; }
           out=$2; shift 2 ;;
    --no-setup) setup=0; shift ;;
    -h|--help) sed -n '3,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "demo: error: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done

build=${BUILD_DIR:-build}
if ((setup)); then
  echo "demo: scripts/setup.sh (packages + build in $build/)"
  BUILD_DIR=$build scripts/setup.sh
fi
bin=$build/bin
for exe in tracker_node player_node fap_tool; do
  [ -x "$bin/$exe" ] || { echo "demo: error: $bin/$exe is missing (run scripts/setup.sh)" >&2; exit 1; }
done

clip=$(scripts/fetch_media.sh)
mkdir -p "$out"
limit=()
((frames > 0)) && limit=(--max-frames "$frames")

echo "demo: tracking $clip -> $out/"
"$bin/tracker_node" --input "$clip" --auto-init "${limit[@]}" \
  --init-out "$out/init_boxes.json" --points-out "$out/points.json" \
  --fap-out "$out/track.fap" --track-out "$out/track.csv" --overlay "$out/overlay.mp4" \
  --stats-json "$out/tracker_stats.json"

"$bin/fap_tool" info "$out/track.fap" > "$out/track_fap_info.txt"

# player_node has no live DDS mode yet, so the clone is rendered from the tracker's .fap file
# (the same frames tracker_node --publish sends over DDS).
echo "demo: player_node has no live DDS mode yet: rendering the clone from $out/track.fap"
"$bin/player_node" --fap "$out/track.fap" --out "$out/avatar.mp4" \
  --texture "$out/points_neutral.png" --texture-points "$out/points.json" \
  --stats-json "$out/player_stats.json" --no-progress

echo "demo: done. Outputs in $out/:"
for f in overlay.mp4 avatar.mp4 track.fap track.csv tracker_stats.json player_stats.json \
         points.json points_neutral.png init_boxes.json track_fap_info.txt; do
  [ -e "$out/$f" ] && printf '  %-22s %10s bytes\n' "$f" "$(stat -c %s "$out/$f")"
done
python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); print("  tracker: %d frames, %d lost, tracking %.0f fps, end to end %.0f fps" % (s["frames"], s["frames_lost"], s["fps_tracking"], s["fps_end_to_end"]))' "$out/tracker_stats.json" 2>/dev/null || true
