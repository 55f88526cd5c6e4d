#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The paper's two computers on one machine: a sender in one network namespace, players in
# another, joined by a veth pair (198.18.0.0/15, the benchmark range; no route out), each side
# with a Cyclone config naming its veth (unicast peers, no multicast). Shows that frames flow,
# the bytes and packets per frame on the wire (the veth's own counters) raw vs coded at 25 fps,
# then, with 5 % random loss on the link in both directions (nftables numgen), that reliable
# delivery loses no frame and keeps the order, best effort never shows an older pose and what
# it drops (measured), and the coded stream decodes correctly again after each loss (at the
# next intra packet).
# Root only: exits 77 (skipped) without root, ip, nft or network namespaces. Namespaces and
# temporary files are always removed.
# Usage: scripts/two_hosts.sh [--short] [--build DIR] [--fap FILE] [--frames N] [--loss PERCENT]
#   --short  the ctest run: fewer frames, the loss runs at 100 Hz (about 30 s in all)
#   --fap    the frames sent (default: ../shared/data/fap/vreng/jag.fap when present, else the
#            transport tests' pattern); --frames per run (default 500, --short 100);
#            --loss each way in the lossy runs (default 5)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
build=$repo/build
short=0
loss_percent=5
frames=
fap=
for ((i = 1; i <= $#; ++i)); do
  arg=${!i}
  case "$arg" in
    --short) short=1 ;;
    --build|--fap|--frames|--loss)
      ((i++)) || true
      [ "$i" -le $# ] || { echo "two_hosts: error: $arg needs a value" >&2; exit 2; }
      case "$arg" in
        --build) build=${!i} ;; --fap) fap=${!i} ;; --frames) frames=${!i} ;; --loss) loss_percent=${!i} ;;
      esac ;;
    -h|--help) sed -n '3,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "two_hosts: error: unknown option '$arg' (see --help)" >&2; exit 2 ;;
  esac
done
if [ -n "$frames" ] && ! [[ "$frames" =~ ^[1-9][0-9]*$ ]]; then
  echo "two_hosts: error: --frames must be a positive integer, got '$frames'" >&2; exit 2
fi
if ! [[ "$loss_percent" =~ ^[0-9]+$ ]] || ((loss_percent > 50)); then
  echo "two_hosts: error: --loss must be a whole percentage in 0..50, got '$loss_percent'" >&2; exit 2
fi

skip() { echo "two_hosts: skipped: $*" >&2; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "needs root (network namespaces, a veth pair, nftables)"
command -v ip >/dev/null || skip "'ip' not found (scripts/setup.sh installs iproute2)"
command -v nft >/dev/null || skip "'nft' not found (scripts/setup.sh installs nftables)"
command -v jq >/dev/null || { echo "two_hosts: error: 'jq' not found (scripts/setup.sh installs it)" >&2; exit 1; }
peer=$build/bin/fap_transport_peer
player_node=$build/bin/player_node
for exe in "$peer" "$player_node"; do
  [ -x "$exe" ] || { echo "two_hosts: error: $exe not built (cmake --build $build)" >&2; exit 1; }
done
if [ -z "$fap" ] && [ -f "$repo/../shared/data/fap/vreng/jag.fap" ]; then
  fap=$repo/../shared/data/fap/vreng/jag.fap
fi
[ -z "$fap" ] || [ -f "$fap" ] || { echo "two_hosts: error: --fap '$fap': no such file" >&2; exit 1; }

if ((short)); then
  frames=${frames:-100}; loss_frames=$((3 * frames)); loss_period_ms=10; idle_ms=1000
else
  frames=${frames:-500}; loss_frames=$frames; loss_period_ms=40; idle_ms=3000
fi
intra_period=25

tx=fapcast-tx-$$ rx=fapcast-rx-$$
tmp=$(mktemp -d)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  ip netns del "$tx" 2>/dev/null || true
  ip netns del "$rx" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

ip netns add "$tx" 2>/dev/null || skip "cannot create a network namespace (ip netns add: no permission?)"
ip netns add "$rx"
ip link add vtx netns "$tx" type veth peer name vrx netns "$rx" 2>/dev/null || skip "cannot create a veth pair"
for side in "$tx:vtx:198.18.0.1" "$rx:vrx:198.18.0.2"; do
  IFS=: read -r ns dev addr <<<"$side"
  # No IPv6: its neighbour discovery would add packets to the counters.
  ip netns exec "$ns" sysctl -qw net.ipv6.conf.all.disable_ipv6=1 net.ipv6.conf.default.disable_ipv6=1
  ip -n "$ns" link set lo up
  ip -n "$ns" addr add "$addr/24" dev "$dev"
  ip -n "$ns" link set "$dev" up
  cat >"$tmp/$dev.xml" <<XML
<CycloneDDS><Domain Id="any">
 <General><Interfaces><NetworkInterface name="$dev"/></Interfaces><AllowMulticast>false</AllowMulticast></General>
 <Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>9</MaxAutoParticipantIndex>
  <Peers><Peer address="198.18.0.1"/><Peer address="198.18.0.2"/></Peers></Discovery>
</Domain></CycloneDDS>
XML
done

# --- the sender and the players: the only lines that name the programs -------------------------
# Each replaces the shell it runs in (always started with &), so its pid is the program's.
# sender WIRE DELIVERY PERIOD_MS READERS SUMMARY: publishes $frames frames from the tx namespace
# once READERS readers matched; the summary holds the veth counters of the idle and stream windows.
sender() {
  local wire_flag=(); [ "$1" = coded ] && wire_flag=(--coded --intra-period "$intra_period")
  exec ip netns exec "$tx" "$peer" publish --dds-config "$tmp/vtx.xml" --face alice "${wire_flag[@]}" \
    ${fap:+--fap "$fap"} --send-time --delivery "$2" --frames "$frames" --period-ms "$3" \
    --wait-readers "$4" --timeout-ms 30000 --idle-ms "$idle_ms" --hold-ms 1500 \
    --count-interface vtx --summary-json "$5"
}
# player WIRE DELIVERY SUMMARY: receives (and decodes) alice in the rx namespace until it got
# every frame or the sender is gone; the summary holds samples_received, frames_lost, latency.
player() {
  local wire_flag=(); [ "$1" = coded ] && wire_flag=(--coded)
  exec ip netns exec "$rx" "$peer" subscribe --dds-config "$tmp/vrx.xml" --faces alice "${wire_flag[@]}" \
    ${fap:+--fap "$fap"} --send-time --delivery "$2" --frames "$frames" --until-gone \
    --timeout-ms 120000 --summary-json "$3"
}
# render_player SECONDS STATS: player_node --live --reliable in the rx namespace (either wire).
render_player() {
  exec ip netns exec "$rx" "$player_node" --live --reliable --dds-config "$tmp/vrx.xml" --face-id alice \
    --out "$tmp/player.avi" --size 64x64 --msaa 0 --duration "$1" --stats-json "$2" --log-level warn
}
# -------------------------------------------------------------------------------------------------

failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
# run NAME WIRE SENDER_DELIVERY PERIOD_MS PLAYER...: one sender and the players (each a
# delivery, or "render"); waits for all; leaves $tmp/NAME.sender.json and $tmp/NAME.<i>.json.
run() {
  local name=$1 wire=$2 sender_delivery=$3 period=$4; shift 4
  local i=0 spec ppids=()
  for spec in "$@"; do
    if [ "$spec" = render ]; then
      render_player "$(((frames * period + 999) / 1000 + 6))" "$tmp/$name.$i.json" >"$tmp/$name.$i.log" 2>&1 &
    else
      player "$wire" "$spec" "$tmp/$name.$i.json" >"$tmp/$name.$i.log" 2>&1 &
    fi
    ppids+=($!); pids+=($!); i=$((i + 1))
  done
  sender "$wire" "$sender_delivery" "$period" "$#" "$tmp/$name.sender.json" >"$tmp/$name.sender.log" 2>&1 &
  local spid=$!; pids+=("$spid")
  wait "$spid" || fail "$name: sender failed: $(tail -n 3 "$tmp/$name.sender.log")"
  for i in "${!ppids[@]}"; do
    wait "${ppids[$i]}" || true
    [ -s "$tmp/$name.$i.json" ] || fail "$name: player $i wrote no summary: $(tail -n 3 "$tmp/$name.$i.log")"
  done
}
j() { jq -r "$2" "$1" 2>/dev/null || echo '?'; }
ms() { jq -r '.latency_ms | "\(.median*100|round/100) / \(.p99*100|round/100) / \(.max*100|round/100)"' "$1" 2>/dev/null || echo '?'; }

echo "# two hosts: namespaces $tx (vtx 198.18.0.1) and $rx (vrx 198.18.0.2), one veth pair"
echo "# frames: ${fap:-the test pattern (frame_pattern.hpp)}, $frames per run; coded: fap_quant 1, intra period $intra_period"
echo "# $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"

# --- 1. frames flow; bytes and packets per frame at 25 fps, no loss, one reliable player --------
echo
echo "## on the wire at 25 fps, no loss, one reliable player (veth counters, link layer: Ethernet + IP + UDP + RTPS)"
echo "| wire | frames got | lost | payload B/frame | sender -> player B/frame | packets/frame | player -> sender B/frame | packets/frame | gross B/frame both ways | idle B/s both ways |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for wire in raw coded; do
  run "wire-$wire" "$wire" reliable 40 reliable
  s=$tmp/wire-$wire.sender.json p=$tmp/wire-$wire.0.json
  [ "$(j "$p" .samples_received)" = "$frames" ] && [ "$(j "$p" .frames_lost)" = 0 ] && [ "$(j "$p" .exact)" = true ] ||
    fail "wire-$wire: the player got $(j "$p" .samples_received)/$frames frames, lost $(j "$p" .frames_lost), exact $(j "$p" .exact)"
  # Net of the idle window's rate (liveliness and discovery traffic that flows without frames;
  # an SPDP round every 30 s falls in one window or the other, about 15 B/frame of noise).
  jq -r --arg wire "$wire" --argjson f "$frames" --slurpfile p "$p" '
    def net(k): (.stream[k] - .idle[k] * .stream.seconds / .idle.seconds) / $f;
    "| \($wire) | \($p[0].samples_received) | \($p[0].frames_lost) | \(if .payload_bytes_per_frame then (.payload_bytes_per_frame*10|round/10) else "—" end) | \(net("tx_bytes")*10|round/10) | \(net("tx_packets")*100|round/100) | \(net("rx_bytes")*10|round/10) | \(net("rx_packets")*100|round/100) | \((.stream.tx_bytes + .stream.rx_bytes) / $f | round) | \(((.idle.tx_bytes + .idle.rx_bytes) / .idle.seconds)|round) |"' "$s" ||
    fail "wire-$wire: no sender summary"
done

# --- 2. 5 % random loss on what each side receives -------------------------------------------------
for side in "$tx:vtx" "$rx:vrx"; do
  IFS=: read -r ns dev <<<"$side"
  ip netns exec "$ns" nft add table inet fapcast_loss
  ip netns exec "$ns" nft add chain inet fapcast_loss input '{ type filter hook input priority 0; policy accept; }'
  ip netns exec "$ns" nft add rule inet fapcast_loss input iifname "$dev" numgen random mod 100 '<' "$loss_percent" counter drop
done
dropped() { ip netns exec "$1" nft list chain inet fapcast_loss input | sed -n 's/.*counter packets \([0-9]*\) .*/\1/p'; }

echo
frames=$loss_frames  # the lossy runs: enough frames that the measured rate means something
echo "## $loss_percent % random loss each way (nftables numgen), $frames frames every $loss_period_ms ms"
echo "| wire | sender | player | frames got | lost | drop rate | in order | as sent | resyncs | longest gap | latency ms median / p99 / max |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
row() {  # WIRE SENDER_DELIVERY PLAYER_DELIVERY SUMMARY
  jq -r --arg w "$1" --arg s "$2" --arg d "$3" --argjson f "$frames" --arg lat "$(ms "$4")" '
    "| \($w) | \($s) | \($d) | \(.samples_received) | \(.frames_lost) | \((.frames_lost / $f * 1000 | round) / 10) % | \(.in_order) | \(.exact) | \(.faces.alice.resyncs // 0) | \(.faces.alice.longest_gap // "?") | \($lat) |"' "$4"
}
check_reliable() {  # NAME SUMMARY: every frame, in order, as sent
  [ "$(j "$2" .samples_received)" = "$frames" ] && [ "$(j "$2" .frames_lost)" = 0 ] &&
    [ "$(j "$2" .in_order)" = true ] && [ "$(j "$2" .exact)" = true ] ||
    fail "$1: the reliable player got $(j "$2" .samples_received)/$frames, lost $(j "$2" .frames_lost), in order $(j "$2" .in_order), as sent $(j "$2" .exact)"
}
check_best_effort() {  # NAME SUMMARY: never an older or a wrong pose; loses what the link loses
  local lost; lost=$(j "$2" .frames_lost)
  [ "$(j "$2" .in_order)" = true ] && [ "$(j "$2" .exact)" = true ] ||
    fail "$1: best effort showed an older or a wrong pose (in order $(j "$2" .in_order), as sent $(j "$2" .exact))"
  if ((loss_percent == 0)); then
    [ "$lost" = 0 ] || fail "$1: best effort lost $lost frames on a link without loss"
  elif [[ "$1" == *raw* ]]; then
    # Raw frames are one packet each: none lost, or over 4x the link's rate, is not that loss.
    [ "$lost" != '?' ] && ((lost > 0 && lost * 100 < frames * loss_percent * 4)) ||
      fail "$1: best effort lost $lost of $frames frames (link loss $loss_percent %)"
  else
    [ "$(j "$2" .faces.alice.resyncs)" != 0 ] && [ "$(j "$2" .samples_received)" != 0 ] ||
      fail "$1: the coded best-effort player never resynchronised (resyncs $(j "$2" .faces.alice.resyncs), frames $(j "$2" .samples_received))"
  fi
}
# A reliable sender serves reliable and best-effort players at once (raw: and player_node);
# the long run adds a best-effort sender, whose players lose only what the link drops.
for wire in raw coded; do
  players=(reliable best-effort)
  players+=(render)
  run "loss-$wire" "$wire" reliable "$loss_period_ms" "${players[@]}"
  row "$wire" reliable reliable "$tmp/loss-$wire.0.json"
  row "$wire" reliable best-effort "$tmp/loss-$wire.1.json"
  check_reliable "loss-$wire" "$tmp/loss-$wire.0.json"
  check_best_effort "loss-$wire" "$tmp/loss-$wire.1.json"
  got=$(j "$tmp/loss-$wire.2.json" .samples_received)
  echo "| $wire | reliable | player_node --live --reliable (renders) | $got | $(j "$tmp/loss-$wire.2.json" .frames_lost) | | | | | | |"
  [ "$got" = "$frames" ] || fail "loss-$wire: player_node --live --reliable received $got of $frames samples"
  if ((!short)); then
    run "loss-$wire-be" "$wire" best-effort "$loss_period_ms" best-effort
    row "$wire" best-effort best-effort "$tmp/loss-$wire-be.0.json"
    check_best_effort "loss-$wire-be" "$tmp/loss-$wire-be.0.json"
  fi
done
# The nodes themselves across the lossy link: tracker_node replaying the .fap (coded, its default)
# to player_node --live --reliable --no-render.
if [ -n "$fap" ]; then
  ip netns exec "$rx" "$player_node" --live --reliable --no-render --dds-config "$tmp/vrx.xml" \
    --face-id bob --frames "$frames" --duration 120 --stats-json "$tmp/nodes.player.json" \
    --log-level warn >"$tmp/nodes.player.log" 2>&1 &
  ppid=$!
  ip netns exec "$tx" "$build/bin/tracker_node" --input "$fap" --loop --max-frames "$frames" --publish \
    --dds-config "$tmp/vtx.xml" --face-id bob --wait-readers 1 --stats-json "$tmp/nodes.tracker.json" \
    --log-level warn >"$tmp/nodes.tracker.log" 2>&1 || fail "nodes: tracker_node failed: $(tail -n 3 "$tmp/nodes.tracker.log")"
  wait "$ppid" || fail "nodes: player_node failed: $(tail -n 3 "$tmp/nodes.player.log")"
  got=$(j "$tmp/nodes.player.json" .samples_received)
  echo "| coded | tracker_node (replay) | player_node --live --reliable --no-render | $got | $(j "$tmp/nodes.player.json" .frames_lost) | | | | | | $(j "$tmp/nodes.player.json" .latency_ms.median) / $(j "$tmp/nodes.player.json" .latency_ms.p99) / $(j "$tmp/nodes.player.json" .latency_ms.max) |"
  [ "$got" = "$frames" ] && [ "$(j "$tmp/nodes.player.json" .frames_lost)" = 0 ] ||
    fail "nodes: player_node received $got of $frames frames, lost $(j "$tmp/nodes.player.json" .frames_lost)"
fi
echo
echo "nftables dropped: $(dropped "$rx") packets towards the players, $(dropped "$tx") towards the sender (all runs with loss, discovery included)"
echo "veth totals (ip -s link, whole script):"
ip -n "$tx" -s link show vtx | sed -n '/RX:/,$p' | sed 's/^/    vtx /'
if ((failures)); then
  echo "two_hosts: $failures check(s) failed"
  exit 1
fi
echo "two_hosts: all checks passed"
