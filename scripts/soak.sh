#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Soak: a .fap replayed onto loopback DDS for MINUTES to PLAYERS receiving players (reliable),
# sampling every process's memory; then per player frames received and lost, latency in the first
# and the last minute (drift), and memory growth after the first minute. Not part of the tests.
# Usage: scripts/soak.sh [--minutes 10] [--players 8] [--out DIR] [--render K]
#   --render K   K of the players render (640x480 .mp4, no MSAA), the others receive and decode
#                only (--no-render); default 1
# env: BUILD_DIR (default build). Writes DIR/soak.md (default DIR: out/soak). Exit 1 when a player
# lost a frame or a process died.
set -euo pipefail
cd "$(dirname "$0")/.."

minutes=10
players=8
render=1
out=out/soak
while (($#)); do
  case "$1" in
    --minutes) [[ "${2:-}" =~ ^[0-9]+(\.[0-9]+)?$ ]] || { echo "soak: error: --minutes needs a number, got '${2:-}'" >&2; exit 2; }
               minutes=$2; shift 2 ;;
    --players) [[ "${2:-}" =~ ^[1-9][0-9]?$ ]] || { echo "soak: error: --players needs 1..99, got '${2:-}'" >&2; exit 2; }
               players=$2; shift 2 ;;
    --render) [[ "${2:-}" =~ ^[0-9]+$ ]] || { echo "soak: error: --render needs a number, got '${2:-}'" >&2; exit 2; }
              render=$2; shift 2 ;;
    --out) [ -n "${2:-}" ] || { echo "soak: error: --out needs a folder" >&2; exit 2; }
           out=$2; shift 2 ;;
    -h|--help) sed -n '3,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "soak: error: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
((render <= players)) || { echo "soak: error: --render $render is more than --players $players" >&2; exit 2; }
bin=${BUILD_DIR:-build}/bin
for exe in tracker_node player_node; do
  [ -x "$bin/$exe" ] || { echo "soak: error: $bin/$exe is missing (run scripts/setup.sh)" >&2; exit 1; }
done
rm -rf "$out"
mkdir -p "$out"
seconds=$(awk -v m="$minutes" 'BEGIN { printf "%d", m * 60 }')
source scripts/dds_domain.sh
hold_dds_domain  # sets $domain, one no test or other bench holds

# The animation: the demo clip tracked once (200 s, 4998 frames), replayed in a loop.
clip=$(scripts/fetch_media.sh)
"$bin/tracker_node" --input "$clip" --auto-init --fap-out "$out/source.fap" --log-level warn

pids=()
cleanup() { kill "${pids[@]}" 2>/dev/null || true; }
trap cleanup EXIT
for ((i = 0; i < players; i++)); do
  sink=(--no-render)
  ((i < render)) && sink=(--out "$out/player_$i.mp4" --size 640x480 --msaa 0)
  "$bin/player_node" --live --reliable --face-id soak --domain "$domain" "${sink[@]}" \
    --duration $((seconds + 20)) --frame-log "$out/player_$i.csv" \
    --stats-json "$out/player_$i.json" --no-progress --log-level warn &
  pids+=($!)
done
"$bin/tracker_node" --input "$out/source.fap" --loop --publish --face-id soak --domain "$domain" \
  --wait-readers "$players" --max-frames $((seconds * 25)) \
  --stats-json "$out/sender.json" --log-level warn &
sender=$!
pids+=("$sender")

# Memory of every process every 10 s (VmRSS, kB), until the sender is done.
echo "t_s,pid,role,rss_kb" > "$out/rss.csv"
start=$SECONDS
while kill -0 "$sender" 2>/dev/null; do
  for ((i = 0; i <= players; i++)); do
    pid=${pids[$i]}
    role=player_$i
    ((i == players)) && role=sender
    rss=$(awk '/^VmRSS:/ { print $2 }' "/proc/$pid/status" 2>/dev/null || true)
    [ -n "$rss" ] && echo "$((SECONDS - start)),$pid,$role,$rss" >> "$out/rss.csv"
  done
  sleep 10
done
sender_rc=0
wait "$sender" || sender_rc=$?
sleep 2
kill -INT "${pids[@]:0:players}" 2>/dev/null || true
player_rc=0
for pid in "${pids[@]:0:players}"; do
  wait "$pid" || player_rc=$?
done
trap - EXIT

# p50 / p99 of a frame log's latency_ms over its first or last 60 s (by its t_s column).
latency_window() {
  awk -F, -v which="$2" 'NR == 1 { for (c = 1; c <= NF; c++) col[$c] = c; next }
    $col["latency_ms"] != "" { n++; t[n] = $col["t_s"]; l[n] = $col["latency_ms"] }
    END { for (i = 1; i <= n; i++)
            if ((which == "first" && t[i] < t[1] + 60) || (which == "last" && t[i] > t[n] - 60)) print l[i] }' "$1" |
    sort -g | awk '{ v[NR] = $1 } END { if (NR == 0) print "-"; else printf "%.2f / %.2f", v[int(0.5 * (NR - 1)) + 1], v[int(0.99 * (NR - 1)) + 1] }'
}

# The figures: one row per player, the sender last.
{
  echo "# Soak: $minutes min, $players players ($render rendering), $(date -u +%FT%TZ)"
  echo
  echo "machine: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores; sender exit $sender_rc, players exit $player_rc"
  echo
  echo "| process | frames received | lost | latency p50 / p99, first minute (ms) | last minute (ms) | RSS at 1 min -> end (MiB) |"
  echo "|---|---|---|---|---|---|"
  for ((i = 0; i <= players; i++)); do
    role=player_$i
    ((i == players)) && role=sender
    mem=$(awk -F, -v r="$role" '$3 == r && $1 >= 60 { if (first == "") first = $4; last = $4 }
      END { if (first == "") print "-"; else printf "%.1f -> %.1f", first / 1024, last / 1024 }' "$out/rss.csv")
    if ((i == players)); then
      echo "| sender | - | - | - | - | $mem |"
      continue
    fi
    stats=$(jq -r '"\(.samples_received) | \(.frames_lost)"' "$out/player_$i.json" 2>/dev/null || echo "- | -")
    lat="$(latency_window "$out/player_$i.csv" first) | $(latency_window "$out/player_$i.csv" last)"
    echo "| player $i | $stats | $lat | $mem |"
  done
} > "$out/soak.md"
cat "$out/soak.md"
lost=$(jq -s 'map(.frames_lost) | add' "$out"/player_*.json)
((sender_rc == 0 && player_rc == 0 && lost == 0)) || { echo "soak: error: $lost frames lost, sender exit $sender_rc, players exit $player_rc" >&2; exit 1; }
