#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The cost of watching a live player: tracker_node replays a real .fap (looped, 25 fps) to one
# player_node --live --serve at 640x480, watched by 0, 1 and 16 viewers (curl reading
# /stream.mjpg); each run prints the player's CPU (% of one core, over the viewers' time), its
# latency to the pixel (latency_ms) and source -> served (serve.served_latency_ms), p50 and p99.
# Usage: tests/bench/serve_viewers.sh BUILD_DIR [SECONDS] [PLAYER_ARGS...]   (default 15 s)
#   e.g. tests/bench/serve_viewers.sh build 15 --msaa 0
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:?usage: serve_viewers.sh BUILD_DIR [SECONDS] [PLAYER_ARGS...]}" && pwd)
seconds=${2:-15}
shift $(($# >= 2 ? 2 : 1))
data=${FAP_SHARED_DATA:-$here/../../../shared/data}
fap=$data/fap/xface-new/joy.fap
[ -f "$fap" ] || { echo "serve_viewers: error: no $fap (set FAP_SHARED_DATA)" >&2; exit 1; }
command -v curl >/dev/null || { echo "serve_viewers: error: needs curl" >&2; exit 1; }
source "$here/../../scripts/dds_domain.sh"
hold_dds_domain
tmp=$(mktemp -d)
pids=()
trap 'kill "${pids[@]}" 2>/dev/null || true; rm -rf "$tmp"' EXIT
cpu_ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }
echo "# $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), LP_NUM_THREADS=${LP_NUM_THREADS:-unset}"
echo "# replay $(basename "$fap") looped at 25 fps -> one player_node --live --serve --size 640x480 $*; CPU over ${seconds} s with the viewers on"
for viewers in 0 1 16; do
  "$build/bin/player_node" --live --serve 127.0.0.1:0 --size 640x480 "$@" --domain "$domain" \
    --face-id serve --duration $((seconds + 4)) --stats-json "$tmp/player.json" 2>"$tmp/player.log" &
  player=$!
  for _ in $(seq 100); do grep -q "serving on" "$tmp/player.log" && break; sleep 0.1; done
  url=$(sed -n 's|.*serving on \(http://[0-9.]*:[0-9]*/\).*|\1|p' "$tmp/player.log" | head -1)
  "$build/bin/tracker_node" --input "$fap" --loop --publish --face-id serve --domain "$domain" \
    --wait-readers 1 --max-frames $(((seconds + 6) * 25)) --log-level warn &
  tracker=$!
  pids=("$player" "$tracker")
  sleep 1
  for ((v = 0; v < viewers; v++)); do
    curl -s -N -o /dev/null "${url}stream.mjpg" &
    pids+=($!)
  done
  sleep 1
  t0=$(cpu_ticks "$player")
  sleep "$seconds"
  t1=$(cpu_ticks "$player")
  wait "$player" || true
  kill "${pids[@]:2}" "$tracker" 2>/dev/null || true
  wait 2>/dev/null || true
  python3 - "$viewers" "$tmp/player.json" "$t0" "$t1" "$(getconf CLK_TCK)" "$seconds" <<'PY'
import json, sys
viewers, p = int(sys.argv[1]), json.load(open(sys.argv[2]))
t0, t1, hz, secs = int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), float(sys.argv[6])
cpu = 100.0 * (t1 - t0) / hz / secs
l, s = p["latency_ms"], p["serve"]
sv = s["served_latency_ms"]
f = lambda v: "-" if v is None else f"{v:.2f}"
print(f"{viewers:2d} viewers: player CPU {cpu:5.1f} % of a core | source->pixel ms p50 {f(l['median'])} "
      f"p99 {f(l['p99'])} | source->served ms p50 {f(sv['median'])} p99 {f(sv['p99'])} "
      f"(n={sv['count']}) | encode ms p50 {f(s['encode_ms']['median'])} | parts served "
      f"{s['parts_served']}, skipped {s['parts_skipped']}, pictures encoded {s['pictures_encoded']} | "
      f"render ms p50 {p['render_ms_median']:.2f}")
PY
done
