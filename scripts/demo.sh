#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# End-to-end demo: set up and build, fetch the talking-face clip, track it into FAPs published on
# loopback DDS (the coded stream), render them live with two player_nodes (the sender's clone and the
# built-in head), and leave everything under out/: the videos, a side-by-side video (input | tracked
# overlay | live avatar, in sync), FAP curves sent vs received (PNG) and out/report.md with the
# measured figures. While it runs, the live clone can be watched in a browser (or VLC, ffplay) at the
# URL it prints (player_node --serve).
# Usage: scripts/demo.sh [--frames N] [--out DIR] [--serve ADDR] [--no-setup]
#   --frames N   track only the first N frames (a quick run); default: the whole clip (4998
#                frames, 200 s: the clip is played at its own rate)
#   --out DIR    output folder (default out)
#   --serve ADDR where the clone's player serves its page: [HOST:]PORT (default 127.0.0.1:0, a free
#                port on loopback; e.g. --serve 127.0.0.1:8090)
#   --no-setup   skip scripts/setup.sh (packages installed, build/ already built)
# env: BUILD_DIR (default build), as for scripts/setup.sh
set -euo pipefail
cd "$(dirname "$0")/.."

frames=0
out=out
serve=127.0.0.1:0
setup=1
while (($#)); do
  case "$1" in
    --frames) [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || { echo "demo: error: --frames needs a number >= 1, got '${2:-}'" >&2; exit 2; }
              frames=$2; shift 2 ;;
    --out) [ -n "${2:-}" ] || { echo "demo: error: --out needs a folder" >&2; exit 2; }
           out=$2; shift 2 ;;
    --no-setup) setup=0; shift ;;
    --serve) [ -n "${2:-}" ] || { echo "demo: error: --serve needs [HOST:]PORT" >&2; exit 2; }
             serve=$2; shift 2 ;;
    -h|--help) sed -n '3,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "demo: error: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done

build=${BUILD_DIR:-build}
if ((setup)); then
  echo "demo: scripts/setup.sh (packages + build in $build/)"
  BUILD_DIR=$build scripts/setup.sh
fi
bin=$build/bin
for exe in tracker_node player_node fap_tool side_by_side; do
  [ -x "$bin/$exe" ] || { echo "demo: error: $bin/$exe is missing (run scripts/setup.sh)" >&2; exit 1; }
done

clip=$(scripts/fetch_media.sh)
mkdir -p "$out"
limit=()
((frames > 0)) && limit=(--max-frames "$frames")

# The avatar is rendered live: tracker_node publishes over loopback DDS at the clip's frame rate
# (--realtime) and player_node --live renders the sender's clone from what arrives. The clone's
# texture comes first, from the init frame alone (every output of a run appears only when the run
# is complete), and the live run then starts from the same init boxes, so it has the same neutral.
echo "demo: the sender's neutral face (init on the first frame) -> $out/points.json"
"$bin/tracker_node" --input "$clip" --auto-init --max-frames 1 --init-out "$out/init_boxes.json" \
  --points-out "$out/points.json" --log-level warn
echo "demo: tracking $clip -> $out/ and publishing it on loopback DDS (face id demo)"
"$bin/tracker_node" --input "$clip" --init "$out/init_boxes.json" "${limit[@]}" --realtime \
  --publish --face-id demo --wait-readers 2 \
  --fap-out "$out/track.fap" --track-out "$out/track.csv" --overlay "$out/overlay.mp4" \
  --stats-json "$out/tracker_stats.json" &
tracker_pid=$!
# Two remote viewers of the one stream, as in a broadcast: the sender's clone, and the built-in head.
# Each player is one llvmpipe thread, so the two share the machine's cores with the tracker.
echo "demo: player_node --live x2 (clone -> $out/avatar.mp4, built-in head -> $out/avatar_head.mp4)"
export LP_NUM_THREADS=${LP_NUM_THREADS:-1}
# The clone's player also serves what it renders (--serve): its log goes to the terminal and to
# $out/player_clone.log, where the demo finds the URL to print.
: > "$out/player_clone.log"
"$bin/player_node" --live --face-id demo --out "$out/avatar.mp4" \
  --texture "$out/points_neutral.png" --texture-points "$out/points.json" \
  --frame-log "$out/avatar_frames.csv" --record-fap "$out/received.fap" \
  --stats-json "$out/player_stats.json" --no-progress --serve "$serve" \
  2> >(tee -a "$out/player_clone.log" >&2) &
player_pids=($!)
"$bin/player_node" --live --face-id demo --out "$out/avatar_head.mp4" \
  --stats-json "$out/player_head_stats.json" --no-progress &
player_pids+=($!)
for _ in $(seq 100); do
  grep -q "serving on" "$out/player_clone.log" && break
  sleep 0.1
done
url=$(sed -n 's|.*serving on \(http://[^ ]*/\) .*|\1|p' "$out/player_clone.log" | head -1)
if [ -n "$url" ]; then
  echo "demo: watch the live clone at $url (every face and each alone, the latency; the MJPEG stream is"
  echo "demo:   ${url}stream.mjpg for VLC, ffplay or OBS; ${url}stats.json the player's statistics)"
fi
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

# The story in one video and one page: what the camera saw, what the tracker found, what a viewer got.
echo "demo: side_by_side -> $out/side_by_side.mp4, fap_tool plot -> $out/fap_curves.png, $out/report.md"
"$bin/side_by_side" "$clip" "$out/overlay.mp4" "$out/avatar.mp4" --labels input,tracked,avatar \
  --height 288 --frames-shown 3="$out/avatar_frames.csv" --out "$out/side_by_side.mp4" >/dev/null
"$bin/fap_tool" plot "$out/track.fap" "$out/received.fap" --labels sent,received \
  --faps open_jaw,stretch_l_cornerlip,raise_l_i_eyebrow,close_t_l_eyelid,head_yaw \
  --out "$out/fap_curves.png"
"$bin/fap_tool" bitrate "$out/track.fap" > "$out/bitrate.json"
t=$out/tracker_stats.json p=$out/player_stats.json
{
  echo "# fapcast demo report"
  echo
  echo "$(date -u +%FT%TZ), $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)."
  echo "Input: \`$clip\`, $(jq -r '"\(.frames) frames at \(.width)x\(.height), \(.fps_stream) fps"' "$t"). Outputs: \`side_by_side.mp4\`"
  echo "(input | tracked overlay | live clone avatar, in sync by the avatar's frame log), \`avatar.mp4\`, \`avatar_head.mp4\`,"
  echo "\`overlay.mp4\`, \`track.fap\` (sent), \`received.fap\` (what the clone's player received)."
  echo
  echo "| figure | value |"
  echo "|---|---|"
  jq -r 'def r: . * 10 | round / 10;
         "| tracking (the tracking stage alone, one core) | \(.fps_tracking | floor) frames/s |",
         "| frames tracked / lost (no face) / held | \(.frames) / \(.frames_lost) / \(.frames_held) |",
         "| wire | \(.wire), \(.coded_payload_bytes_per_frame // "-" | if type == "number" then r else . end) payload bytes per frame (\(.intra_packets // "-") intra packets, \(.forced_intra_packets // "-") forced by a new reader) |",
         "| capture -> published (median / p99) | \(.publish_latency_ms.median | r) / \(.publish_latency_ms.p99 | r) ms |"' "$t"
  jq -r '"| MPEG-4 coder on the whole recording | \(.bits_per_frame) bits per frame (\(.kbit_per_s) kbit/s; raw: \(.raw_bits_per_frame) bits) |"' "$out/bitrate.json"
  for f in player_stats.json player_head_stats.json; do
    jq -r --arg f "$f" 'def r: . * 10 | round / 10;
           "| \($f | sub("_stats.json"; "") | sub("player_head"; "built-in head") | sub("player"; "clone")) player: source -> pixel (median / p99 / max) | \(.latency_ms.median | r) / \(.latency_ms.p99 | r) / \(.latency_ms.max | r) ms over \(.latency_ms.count) frames |",
           "| \($f | sub("_stats.json"; "") | sub("player_head"; "built-in head") | sub("player"; "clone")) player: samples received / frames lost / video frames (repeated) | \(.samples_received) / \(.frames_lost) / \(.frames) (\(.frames_repeated)) |",
           (select(.serve) | "| \($f | sub("_stats.json"; "") | sub("player"; "clone")) player over HTTP: source -> served (median / p99), viewers | \(.serve.served_latency_ms.median // "-" | if type == "number" then r else . end) / \(.serve.served_latency_ms.p99 // "-" | if type == "number" then r else . end) ms over \(.serve.served_latency_ms.count) pictures, \(.serve.viewers_total) viewer(s) |")' "$out/$f"
  done
  echo
  echo "Bytes on the wire with RTPS, UDP and IP headers are measured in a network namespace by"
  echo "\`tests/bench/wire_cost.sh\` (docs/system.md); loopback here carries other traffic too."
  echo
  echo "![FAP curves, sent and received](fap_curves.png)"
} > "$out/report.md"

echo "demo: done. Outputs in $out/:"
for f in side_by_side.mp4 overlay.mp4 avatar.mp4 avatar_head.mp4 report.md fap_curves.png track.fap received.fap \
         track.csv tracker_stats.json player_stats.json player_head_stats.json points.json points_neutral.png \
         init_boxes.json track_fap_info.txt; do
  [ -e "$out/$f" ] && printf '  %-22s %10s bytes\n' "$f" "$(stat -c %s "$out/$f")"
done
sed -n '/^| figure/,/^$/p' "$out/report.md"
