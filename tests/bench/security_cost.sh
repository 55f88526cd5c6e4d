#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The cost of DDS Security at 25 fps on loopback: one-way latency per FAP frame and bytes on lo
# per frame, plain vs --secure (governance: discovery, liveliness, metadata and data encrypted),
# a tracker identity publishing to a player identity. Runs in a private network namespace when
# root (then lo carries only this benchmark's packets); otherwise on the shared lo, where other
# DDS traffic inflates the byte counts (the script says so). In the namespace,
# lo_packet_sizes.py also lists the UDP payload sizes that occur once per frame (the DATA and
# ACKNACK packets).
# Usage: tests/bench/security_cost.sh BUILD_DIR [SECONDS] [RUNS]    (defaults: 10 s, 3 runs)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:?usage: security_cost.sh BUILD_DIR [SECONDS] [RUNS]}
seconds=${2:-10}
runs=${3:-3}
exe=$(cd "$build" && pwd)/bin/bench_security
[ -x "$exe" ] || { echo "security_cost: error: $exe not built (cmake --build $build --target bench_security)" >&2; exit 1; }

SHARED_LO_WARNING="byte counts include other processes' traffic"
# shellcheck source=tests/bench/private_lo.sh
source "$here/private_lo.sh"

pki=$(mktemp -d)
trap 'rm -rf "$pki"' EXIT
"$here/../../scripts/make_security.sh" "$pki" >/dev/null
frames=$((seconds * 25))
source "$here/../../scripts/dds_domain.sh"
hold_dds_domain
echo "# $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# $frames frames at 25 fps per run, $runs runs per mode"
for run in $(seq "$runs"); do
  for mode in plain secure; do
    sub_args=() pub_args=()
    if [ "$mode" = secure ]; then
      sub_args=(--secure "$pki/player")
      pub_args=(--secure "$pki/tracker")
    fi
    out=$(mktemp)
    sniff_pid=
    if [ "${FAP_IN_NETNS:-0}" = 1 ] && command -v python3 >/dev/null; then
      sniff=$(mktemp)
      python3 "$here/lo_packet_sizes.py" "${FAP_SNIFF_MIN:-$((frames * 9 / 10))}" "$domain" >"$sniff" &
      sniff_pid=$!
      sleep 0.5
    fi
    "$exe" sub --domain "$domain" --frames "$frames" "${sub_args[@]}" >"$out" 2>/dev/null &
    sub_pid=$!
    wire=$("$exe" pub --domain "$domain" --frames "$frames" --fps 25 "${pub_args[@]}" 2>&1)
    wait "$sub_pid" || true
    printf '%-6s run %d: %s | %s\n' "$mode" "$run" "$(grep latency_us "$out" || echo 'no latency line')" "$(grep '^wire' <<<"$wire")"
    grep -v '^wire' <<<"$wire" | sed 's/^/    cyclone: /' || true
    if [ -n "$sniff_pid" ]; then
      kill -TERM "$sniff_pid"; wait "$sniff_pid" || true
      echo "    UDP payload sizes seen at least once per frame (size x count): $(grep udp_payload= "$sniff" | sed 's/udp_payload=\([0-9]*\) count=\([0-9]*\)/\1 B x \2/' | paste -sd, -)"
      read -r up ub < <(sed -n 's/^user_packets=\([0-9]*\) user_udp_payload_bytes=\([0-9]*\)/\1 \2/p' "$sniff")
      echo "    user-data ports (DATA, HEARTBEAT, ACKNACK; whole run): $(awk -v p="$up" -v b="$ub" -v f="$frames" 'BEGIN { printf "%.2f packets/frame, %.1f B UDP payload/frame, %.1f B IP/frame", p / f, b / f, (b + 28 * p) / f }')"
      rm -f "$sniff"
    fi
    rm -f "$out"
  done
done
