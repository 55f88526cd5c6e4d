#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Broadcast at scale on one machine: one sender at 25 fps to N = 1, 8, 32, 64 subscribing
# players that receive and decode only, plus one player_node that renders, all with reliable
# delivery on the built-in loopback config (at most 100 participants: MaxAutoParticipantIndex
# 99). Per N: frames each player got, frames lost, latency (send -> received and decoded)
# p50/p99, CPU per player and of the sender over the stream (utime + stime from /proc/PID/stat,
# read when the first frame goes and after the last). Then 8 rendering players at 25 fps:
# frames rendered, repeated (a tick whose frame was not ready in time) and dropped.
# As root it runs in a private network namespace (lo carries this benchmark only). Not a ctest.
# Usage: tests/bench/broadcast.sh [BUILD_DIR] [--seconds S] [--counts "1 8 32 64"]
#        [--renderers N] [--fap FILE] [--coded]
#   defaults: build, 20 s per N, 8 renderers, ../shared/data/fap/vreng/jag.fap when present
#   (else the transport tests' pattern), raw FapStream; --coded: the CodedStream (the rendering
#   player_node reads the raw stream only, so it is left out)
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
build=$repo/build
seconds=20
counts="1 8 32 64"
renderers=8
fap=
wire=raw
args=("$@")
for ((i = 0; i < ${#args[@]}; ++i)); do
  arg=${args[$i]}
  case "$arg" in
    --seconds|--counts|--renderers|--fap)
      ((++i < ${#args[@]})) || { echo "broadcast: error: $arg needs a value" >&2; exit 2; }
      case "$arg" in
        --seconds) seconds=${args[$i]} ;; --counts) counts=${args[$i]} ;;
        --renderers) renderers=${args[$i]} ;; --fap) fap=${args[$i]} ;;
      esac ;;
    --coded) wire=coded ;;
    -h|--help) sed -n '3,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "broadcast: error: unknown option '$arg' (see --help)" >&2; exit 2 ;;
    *) build=$arg ;;
  esac
done
[[ "$seconds" =~ ^[1-9][0-9]*$ ]] || { echo "broadcast: error: --seconds must be a positive integer, got '$seconds'" >&2; exit 2; }
[[ "$renderers" =~ ^[0-9]+$ ]] || { echo "broadcast: error: --renderers must be an integer, got '$renderers'" >&2; exit 2; }
for n in $counts; do
  [[ "$n" =~ ^[1-9][0-9]*$ ]] && ((n <= 96)) || { echo "broadcast: error: --counts: '$n' is not in 1..96 (100 participants per host)" >&2; exit 2; }
done
command -v jq >/dev/null || { echo "broadcast: error: 'jq' not found (scripts/setup.sh installs it)" >&2; exit 1; }
peer=$(cd "$build" && pwd)/bin/fap_transport_peer
player_node=$(cd "$build" && pwd)/bin/player_node
for exe in "$peer" "$player_node"; do
  [ -x "$exe" ] || { echo "broadcast: error: $exe not built (cmake --build $build)" >&2; exit 1; }
done
if [ -z "$fap" ] && [ -f "$repo/../shared/data/fap/vreng/jag.fap" ]; then
  fap=$repo/../shared/data/fap/vreng/jag.fap
fi

if [ "${FAP_IN_NETNS:-0}" != 1 ] && [ "$(id -u)" -eq 0 ] && command -v unshare >/dev/null; then
  exec env FAP_IN_NETNS=1 unshare -n bash -c 'ip link set lo up && exec "$0" "$@"' "$0" "$@"
fi

frames=$((seconds * 25))
source "$repo/scripts/dds_domain.sh"
hold_dds_domain
tmp=$(mktemp -d)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
hz=$(getconf CLK_TCK)

# --- the sender and the players: the only lines that name the programs -------------------------
# Each replaces the shell it runs in (always started with &): its pid is the program's.
# sender READERS: $frames frames at 25 fps once READERS readers matched; prints "streaming" and
# "sent N" on stderr (the CPU snapshots are taken there).
sender() {
  exec "$peer" publish --domain "$domain" --face bcast ${coded_flag:+--coded} ${fap:+--fap "$fap"} \
    --send-time --frames "$frames" --period-ms 40 --wait-readers "$1" --timeout-ms 180000 \
    --hold-ms 2000 --verbose --summary-json "$tmp/sender.json"
}
# player SUMMARY: receives and decodes every frame (reliable), no rendering.
player() {
  exec "$peer" subscribe --domain "$domain" --faces bcast ${coded_flag:+--coded} ${fap:+--fap "$fap"} \
    --send-time --frames "$frames" --until-gone --timeout-ms 300000 --summary-json "$1"
}
# render_player SECONDS STATS: player_node --live --reliable at 640x480, 25 fps.
render_player() {
  exec "$player_node" --live --reliable --domain "$domain" --face-id bcast --out "$tmp/render-$RANDOM$RANDOM.avi" \
    --size 640x480 --duration "$1" --stats-json "$2" --log-level warn --no-progress
}
# -------------------------------------------------------------------------------------------------
coded_flag=
[ "$wire" = coded ] && coded_flag=1

ticks() {  # PID: utime + stime in clock ticks (fields 14 and 15 of /proc/PID/stat)
  local stat
  read -r stat 2>/dev/null <"/proc/$1/stat" || { echo "broadcast: error: process $1 ended before its CPU was read" >&2; echo 0; return; }
  stat=${stat##*) }
  # shellcheck disable=SC2086
  set -- $stat
  echo $((${12} + ${13}))
}
wait_for_line() {  # FILE TEXT PID: until FILE holds TEXT, or PID has ended
  until grep -q "$2" "$1" 2>/dev/null; do
    kill -0 "$3" 2>/dev/null || return 1
    sleep 0.05
  done
}
pct() { awk -v t="$1" -v hz="$hz" -v s="$2" 'BEGIN { printf "%.2f", 100 * t / hz / s }'; }
# cpu_over_stream SENDER_PID PID...: at the sender's "streaming" line and at its "sent" line,
# the wall clock (w0, w1) and every PID's CPU ticks (t0[PID], t1[PID]). False if it never streamed.
declare -A t0=() t1=()
cpu_over_stream() {
  local spid=$1 pid; shift
  t0=() t1=() w0='' w1=''
  wait_for_line "$tmp/sender.err" streaming "$spid" || return 1
  w0=$EPOCHREALTIME
  for pid in "$@"; do t0[$pid]=$(ticks "$pid"); done
  wait_for_line "$tmp/sender.err" '^fap_transport_peer: sent' "$spid" || return 1
  w1=$EPOCHREALTIME
  for pid in "$@"; do t1[$pid]=$(ticks "$pid"); done
}

echo "# broadcast on loopback: $( [ "${FAP_IN_NETNS:-0}" = 1 ] && echo 'private network namespace' || echo 'WARNING: shared lo (not root)'), domain $domain"
echo "# $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# one sender, $frames frames at 25 fps ($seconds s), wire $wire, frames: ${fap:-the test pattern}"
echo "# CPU % of one core over the stream (first frame sent -> last frame sent)"
echo
echo "| N players | frames per player min / median | lost (all players) | latency ms p50 (median player) | p99 (median / worst player) | CPU % per player median / max | sender CPU % | rendering player: got / repeated / CPU % | discovery s |"
echo "|---|---|---|---|---|---|---|---|---|"
status=0
for n in $counts; do
  rm -f "$tmp"/p-*.json "$tmp"/sender.*
  ppids=()
  t_start=$EPOCHREALTIME
  for ((k = 0; k < n; ++k)); do
    player "$tmp/p-$k.json" >/dev/null 2>"$tmp/p-$k.err" &
    ppids+=($!); pids+=($!)
  done
  readers=$n
  rpid=
  if [ "$wire" = raw ]; then
    render_player "$((seconds + 120))" "$tmp/render.json" >/dev/null 2>"$tmp/render.err" &
    rpid=$!; pids+=($!); readers=$((n + 1))
  fi
  sender "$readers" >/dev/null 2>"$tmp/sender.err" &
  spid=$!; pids+=($!)
  streamed=1
  cpu_over_stream "$spid" "$spid" "${ppids[@]}" ${rpid:+"$rpid"} || streamed=0
  wait "$spid" || { echo "broadcast: N=$n: the sender failed: $(tail -n 2 "$tmp/sender.err")" >&2; status=1; }
  for pid in "${ppids[@]}"; do wait "$pid" || true; done
  if [ -n "$rpid" ]; then kill -TERM "$rpid" 2>/dev/null || true; wait "$rpid" || true; fi
  ((streamed)) || { echo "| $n | the stream never ran to its end | | | | | | | |"; status=1; continue; }
  stream_s=$(awk -v a="$w0" -v b="$w1" 'BEGIN { print b - a }')
  cpu_players=$(for pid in "${ppids[@]}"; do pct "$((t1[$pid] - t0[$pid]))" "$stream_s"; echo; done | sort -g)
  cpu_median=$(sed -n "$(((n + 1) / 2))p" <<<"$cpu_players")
  cpu_max=$(tail -n 1 <<<"$cpu_players")
  cpu_sender=$(pct "$((t1[$spid] - t0[$spid]))" "$stream_s")
  render=
  if [ -n "$rpid" ]; then
    render="$(jq -r '"\(.samples_received) / \(.frames_repeated)"' "$tmp/render.json" 2>/dev/null || echo '?') / $(pct "$((t1[$rpid] - t0[$rpid]))" "$stream_s")"
  fi
  discovery=$(awk -v a="$t_start" -v b="$w0" 'BEGIN { printf "%.1f", b - a }')
  jq -rs --argjson n "$n" --arg cpu "$cpu_median / $cpu_max" --arg sender "$cpu_sender" --arg render "${render:-—}" --arg disc "$discovery" '
    def median: sort | .[(length - 1) / 2 | floor];
    "| \($n) | \(map(.samples_received) | min) / \(map(.samples_received) | median) | \(map(.frames_lost) | add) | \(map(.latency_ms.median) | median * 100 | round / 100) | \(map(.latency_ms.p99) | median * 100 | round / 100) / \(map(.latency_ms.p99) | max * 100 | round / 100) | \($cpu) | \($sender) | \($render) | \($disc) |"' "$tmp"/p-*.json ||
    { echo "| $n | missing summaries: $(cat "$tmp"/p-*.err | sort | uniq -c | head -n 3) |"; status=1; }
  lost=$(jq -s 'map(.frames_lost) | add' "$tmp"/p-*.json 2>/dev/null || echo '?')
  short=$(jq -s --argjson f "$frames" 'map(select(.samples_received != $f)) | length' "$tmp"/p-*.json 2>/dev/null || echo '?')
  [ "$lost" = 0 ] && [ "$short" = 0 ] || { echo "broadcast: N=$n: $short players short of $frames frames, $lost lost (reliable delivery must lose none)" >&2; status=1; }
done

if ((renderers > 0)); then
  echo
  echo "## $renderers rendering players (player_node --live --reliable, 640x480, 25 fps, MSAA 4), one sender, $seconds s"
  echo "| player | samples received | frames written | repeated | dropped ticks | render ms median / p99 | CPU % |"
  echo "|---|---|---|---|---|---|---|"
  rm -f "$tmp"/r-*.json "$tmp"/sender.*
  rpids=()
  duration=$((seconds + 120))  # a bound: SIGTERM ends them with the stream
  for ((k = 0; k < renderers; ++k)); do
    render_player "$duration" "$tmp/r-$k.json" >/dev/null 2>"$tmp/r-$k.err" &
    rpids+=($!); pids+=($!)
  done
  coded_flag='' sender "$renderers" >/dev/null 2>"$tmp/sender.err" &
  spid=$!; pids+=($!)
  cpu_over_stream "$spid" "${rpids[@]}" || true
  wait "$spid" || { echo "broadcast: renderers: the sender failed: $(tail -n 2 "$tmp/sender.err")" >&2; status=1; }
  for pid in "${rpids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  stream_s=$(awk -v a="${w0:-0}" -v b="${w1:-1}" 'BEGIN { print b - a }')
  for k in "${!rpids[@]}"; do
    pid=${rpids[$k]}
    wait "$pid" || true
    jq -r --argjson k "$k" --arg cpu "$(pct "$((${t1[$pid]:-0} - ${t0[$pid]:-0}))" "$stream_s")" '
      "| \($k) | \(.samples_received) | \(.frames) | \(.frames_repeated) | \([(.wall_s * 25 | round) - .frames, 0] | max) | \(.render_ms_median * 100 | round / 100) / \(.render_ms_p99 * 100 | round / 100) | \($cpu) |"' "$tmp/r-$k.json" 2>/dev/null ||
      echo "| $k | no stats: $(tail -n 1 "$tmp/r-$k.err") |"
  done
  echo
  echo "each player renders every tick from its start to the end of the stream (SIGTERM), face or not; dropped ticks = 25 x its wall time - frames written"
fi
exit "$status"
