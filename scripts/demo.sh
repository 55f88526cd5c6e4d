#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# End-to-end demo: set up and build, fetch the talking-face clip, track it into FAPs published on
# loopback DDS, render them live with two player_nodes (the sender's clone and the built-in head), and
# leave everything under out/.
# Usage: scripts/demo.sh [--frames N] [--out DIR] [--no-setup]
#   --frames N   track only the first N frames (a quick run); default: the whole clip (4998
#                frames, 200 s: the clip is played at its own rate)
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
    -h|--help) sed -n '3,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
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

# The avatar is rendered live: tracker_node publishes over loopback DDS at the clip's frame rate
# (--realtime) and player_node --live renders the sender's clone from what arrives. The tracker
# writes the clone texture (--points-out) before it starts tracking and waits for the player.
rm -f "$out/points.json" "$out/points_neutral.png"
echo "demo: tracking $clip -> $out/ and publishing it on loopback DDS (face id demo)"
"$bin/tracker_node" --input "$clip" --auto-init "${limit[@]}" --realtime \
  --publish --face-id demo --wait-readers 2 \
  --init-out "$out/init_boxes.json" --points-out "$out/points.json" \
  --fap-out "$out/track.fap" --track-out "$out/track.csv" --overlay "$out/overlay.mp4" \
  --stats-json "$out/tracker_stats.json" &
tracker_pid=$!
for _ in $(seq 100); do
  [ -f "$out/points.json" ] && break
  kill -0 "$tracker_pid" 2>/dev/null || break
  sleep 0.1
done
if [ ! -f "$out/points.json" ]; then
  wait "$tracker_pid" || true
  echo "demo: error: tracker_node stopped before writing $out/points.json" >&2
  exit 1
fi
# Two remote viewers of the one stream, as in a broadcast: the sender's clone, and the built-in head.
# Each player is one llvmpipe thread, so the two share the machine's cores with the tracker.
echo "demo: player_node --live x2 (clone -> $out/avatar.mp4, built-in head -> $out/avatar_head.mp4)"
export LP_NUM_THREADS=${LP_NUM_THREADS:-1}
"$bin/player_node" --live --face-id demo --out "$out/avatar.mp4" \
  --texture "$out/points_neutral.png" --texture-points "$out/points.json" \
  --stats-json "$out/player_stats.json" --no-progress &
player_pids=($!)
"$bin/player_node" --live --face-id demo --out "$out/avatar_head.mp4" \
  --stats-json "$out/player_head_stats.json" --no-progress &
player_pids+=($!)
tracker_rc=0
wait "$tracker_pid" || tracker_rc=$?
# Let the last frames arrive, then stop the players; they complete their videos on SIGINT.
sleep 1
kill -INT "${player_pids[@]}" 2>/dev/null || true
player_rc=0
for pid in "${player_pids[@]}"; do
  wait "$pid" || player_rc=$?
done
if ((tracker_rc != 0 || player_rc != 0)); then
  echo "demo: error: tracker_node exited $tracker_rc, a player_node exited $player_rc" >&2
  exit 1
fi
"$bin/fap_tool" info "$out/track.fap" > "$out/track_fap_info.txt"

echo "demo: done. Outputs in $out/:"
for f in overlay.mp4 avatar.mp4 avatar_head.mp4 track.fap track.csv tracker_stats.json \
         player_stats.json player_head_stats.json points.json points_neutral.png init_boxes.json track_fap_info.txt; do
  [ -e "$out/$f" ] && printf '  %-22s %10s bytes\n' "$f" "$(stat -c %s "$out/$f")"
done
python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); print("  tracker: %d frames, %d lost, tracking %.0f fps, end to end %.0f fps" % (s["frames"], s["frames_lost"], s["fps_tracking"], s["fps_end_to_end"]))' "$out/tracker_stats.json" 2>/dev/null || true
