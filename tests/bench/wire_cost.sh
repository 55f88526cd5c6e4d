#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Bytes per frame on the wire at 25 fps, raw FapStream vs coded CodedStream: tracker_node replays a
# real .fap (looped; and, when the clip is there, tracks franck.webm in real time) to one
# player_node --live --no-render (best effort, the default). Per wire it reports the FAP payload
# (the coder's packet; for raw the FapStream sample's CDR bytes), the RTPS DATA submessage's
# serialized payload and the UDP payload of the packets that carry it (means over the run), and
# everything sent to the
# user-data ports (DATA, HEARTBEAT, ACKNACK) per frame, with IP and UDP headers. Runs in a private
# network namespace when root (lo then carries this benchmark only); otherwise on the shared lo,
# where only the tracker's own stats (payload bytes) are exact.
# Usage: tests/bench/wire_cost.sh BUILD_DIR [SECONDS]    (default 20 s per run)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:?usage: wire_cost.sh BUILD_DIR [SECONDS]}" && pwd)
seconds=${2:-20}
data=${FAP_SHARED_DATA:-$here/../../../shared/data}
fap=$data/fap/xface-new/joy.fap
clip=$data/video/franck.webm
for exe in tracker_node player_node; do
  [ -x "$build/bin/$exe" ] || { echo "wire_cost: error: $build/bin/$exe not built" >&2; exit 1; }
done
[ -f "$fap" ] || { echo "wire_cost: error: no $fap (set FAP_SHARED_DATA)" >&2; exit 1; }

SHARED_LO_WARNING="no packet counts, only the tracker's payload bytes"
# shellcheck source=tests/bench/private_lo.sh
source "$here/private_lo.sh"
frames=$((seconds * 25))
source "$here/../../scripts/dds_domain.sh"
hold_dds_domain
tmp=$(mktemp -d)
sniff_pid=
trap '[ -z "$sniff_pid" ] || kill "$sniff_pid" 2>/dev/null; rm -rf "$tmp"' EXIT
echo "# $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# $frames frames at 25 fps per run; source, wire: payload | RTPS DATA payload | UDP packet | user ports per frame"

# run SOURCE_NAME WIRE TRACKER_ARGS...
run() {
  local name=$1 wire=$2
  shift 2
  sniff_pid=
  if [ "${FAP_IN_NETNS:-0}" = 1 ]; then
    python3 "$here/lo_packet_sizes.py" "$((frames * 9 / 10))" "$domain" >"$tmp/sniff" &
    sniff_pid=$!
    sleep 0.5
  fi
  "$build/bin/player_node" --live --no-render --domain "$domain" --face-id wire \
    --duration $((seconds + 15)) --frames "$frames" --stats-json "$tmp/player.json" \
    --log-level warn &
  local player_pid=$!
  "$build/bin/tracker_node" "$@" --publish --wire "$wire" --face-id wire --domain "$domain" \
    --wait-readers 1 --max-frames "$frames" --stats-json "$tmp/tracker.json" --log-level warn
  wait "$player_pid" || true
  local payload received
  payload=$(python3 -c 'import json, sys
print("%.1f" % json.load(open(sys.argv[1])).get("coded_payload_bytes_per_frame", 0))' "$tmp/tracker.json")
  received=$(python3 -c 'import json, sys
j = json.load(open(sys.argv[1]))
f = j["faces"].get("wire", {})
print("%d received, %d lost, latency median %.2f ms" % (f.get("received", 0), f.get("lost", 0), j["latency_ms"]["median"]))' "$tmp/player.json")
  if [ -n "$sniff_pid" ]; then
    kill -TERM "$sniff_pid"; wait "$sniff_pid" || true
    sniff_pid=
    local up ub data udp
    read -r up ub < <(sed -n 's/^user_packets=\([0-9]*\) user_udp_payload_bytes=\([0-9]*\)/\1 \2/p' "$tmp/sniff")
    # Means over the run's DATA submessages and the UDP packets that carry them.
    read -r data udp < <(sed -n 's/^user_data=\([0-9]*\) user_data_payload_bytes=\([0-9]*\) user_data_packets=\([0-9]*\) user_data_packet_udp_payload_bytes=\([0-9]*\)/\1 \2 \3 \4/p' "$tmp/sniff" |
      awk '{ printf "%.1f %.1f\n", $2 / $1, $4 / $3 }')
    [ "$wire" = raw ] && payload=$(awk -v d="$data" 'BEGIN { printf "%.1f", d - 4 }')  # the sample's CDR bytes
    printf '%-22s %-5s: payload %6s B | DATA payload %6s B | UDP payload %6s B | %s\n' "$name" "$wire" \
      "$payload" "$data" "$udp" \
      "$(awk -v p="$up" -v b="$ub" -v f="$frames" 'BEGIN { printf "%.2f packets, %.1f B UDP payload, %.1f B IP", p / f, b / f, (b + 28 * p) / f }')"
  else
    printf '%-22s %-5s: payload %6s B (coded only)\n' "$name" "$wire" "$payload"
  fi
  echo "    player: $received"
}

for wire in raw coded; do
  run "replay $(basename "$fap")" "$wire" --input "$fap" --loop
done
if [ -f "$clip" ]; then
  for wire in raw coded; do
    run "track $(basename "$clip")" "$wire" --input "$clip" --auto-init --realtime
  done
fi
