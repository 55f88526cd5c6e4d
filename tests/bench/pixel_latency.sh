#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Latency to the pixel on loopback: tracker_node replays a real .fap (looped, 25 fps, coded wire)
# to one player_node --live at 640x480 writing PNG frames, then an .mp4, then with --no-render;
# each prints the player's latency_ms (a frame's source time -> its image written: the sink's
# write returned; --no-render: decoded) and the tracker's publish_latency_ms.
# Usage: tests/bench/pixel_latency.sh BUILD_DIR [SECONDS] [PLAYER_ARGS...]   (default 20 s)
#   e.g. tests/bench/pixel_latency.sh build 20 --msaa 0
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:?usage: pixel_latency.sh BUILD_DIR [SECONDS] [PLAYER_ARGS...]}" && pwd)
seconds=${2:-20}
shift $(($# >= 2 ? 2 : 1))
data=${FAP_SHARED_DATA:-$here/../../../shared/data}
fap=$data/fap/xface-new/joy.fap
[ -f "$fap" ] || { echo "pixel_latency: error: no $fap (set FAP_SHARED_DATA)" >&2; exit 1; }
frames=$((seconds * 25))
source "$here/../../scripts/dds_domain.sh"
hold_dds_domain
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "# $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), LP_NUM_THREADS=${LP_NUM_THREADS:-unset}"
echo "# replay $(basename "$fap") looped, $frames frames at 25 fps -> one player_node --live --size 640x480 $*"
for out in frames video.mp4 none; do
  sink=(--size 640x480 --out "$tmp/$out" "$@")
  [ "$out" = none ] && sink=(--no-render)
  "$build/bin/player_node" --live "${sink[@]}" --domain "$domain" --face-id pixel \
    --duration $((seconds + 2)) --stats-json "$tmp/player.json" --log-level warn &
  player_pid=$!
  "$build/bin/tracker_node" --input "$fap" --loop --publish --face-id pixel --domain "$domain" \
    --wait-readers 1 --max-frames "$frames" --stats-json "$tmp/tracker.json" --log-level warn
  wait "$player_pid"
  python3 - "$out" "$tmp/player.json" "$tmp/tracker.json" <<'PY'
import json, sys
out, p, t = sys.argv[1], json.load(open(sys.argv[2])), json.load(open(sys.argv[3]))
l, pl = p["latency_ms"], t["publish_latency_ms"]
print(f"{out:10s} latency to the pixel ms: median {l['median']:.2f} p99 {l['p99']:.2f} "
      f"max {l['max']:.2f} (n={l['count']}) | render ms median {p['render_ms_median']:.2f} "
      f"p99 {p['render_ms_p99']:.2f}, frames {p['frames']} repeated {p['frames_repeated']} | "
      f"tracker capture->published ms: median {pl['median']:.3f} p99 {pl['p99']:.3f} "
      f"max {pl['max']:.3f}")
PY
  rm -rf "${tmp:?}/$out"
done
