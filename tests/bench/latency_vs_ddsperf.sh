#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs bench_transport's ping-pong and Cyclone's ddsperf ping/pong in one go, on the same loopback
# config, and prints round-trip latencies side by side (our adapter's overhead as a ratio).
#
# usage: tests/bench/latency_vs_ddsperf.sh [BUILD_DIR] [DDSPERF_SECONDS]
#   BUILD_DIR        a build with FAP_BUILD_BENCH=ON (default: build)
#   DDSPERF_SECONDS  length of each ddsperf run (default: 6; the first second is dropped)
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${1:-$root/build}
secs=${2:-6}
bench="$build/bin/bench_transport"
if [[ ! -x "$bench" ]]; then
    echo "latency_vs_ddsperf.sh: error: $bench not found (build target bench_transport with -DFAP_BUILD_BENCH=ON)" >&2
    exit 1
fi
if ! command -v ddsperf > /dev/null; then
    echo "latency_vs_ddsperf.sh: error: ddsperf not found (Debian package cyclonedds-tools)" >&2
    exit 1
fi

# Both sides use the loopback-only unicast config: nothing leaves lo.
export CYCLONEDDS_URI="file://$root/tests/data/cyclonedds_loopback.xml"
source "$root/scripts/dds_domain.sh"
hold_dds_domain
tmp=$(mktemp -d)
pong_pid=
cleanup() {
    if [[ -n "$pong_pid" ]]; then kill "$pong_pid" 2> /dev/null || true; fi
    rm -rf "$tmp"
}
trap cleanup EXIT

echo "machine: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "config:  $CYCLONEDDS_URI"

"$bench" --benchmark_filter=pingpong --benchmark_format=json > "$tmp/ours.json" 2> "$tmp/ours.err" || {
    cat "$tmp/ours.err" >&2
    exit 1
}

# ddsperf's payload "size" includes its fixed part; 320 B is about a serialised FapStream sample
# (66 int32 values + mask + key + FAP1/2), 48 B a 20-byte coded payload with key and sequence.
for size in 320 48; do
    ddsperf -i "$domain" -D $((secs + 3)) pong waitset > "$tmp/pong.txt" 2>&1 &
    pong_pid=$!
    sleep 0.5
    ddsperf -i "$domain" -D "$secs" ping waitset size "$size" > "$tmp/ping_$size.txt" 2>&1 || true
    kill "$pong_pid" 2> /dev/null || true
    wait "$pong_pid" 2> /dev/null || true
    pong_pid=
done

python3 - "$tmp" << 'PY'
import json, re, statistics, sys
tmp = sys.argv[1]
ours = {b["name"].split("/")[0]: b for b in json.load(open(f"{tmp}/ours.json"))["benchmarks"]}

def ddsperf(size):
    # Lines: "... size 320 mean 65.2us min 20.9us 50% 42.7us 90% 49.8us 99% 1228.8us max ... cnt N"
    # ddsperf prints half the round trip; x2 gives the RTT. Per-second lines, first one dropped.
    rows = []
    for line in open(f"{tmp}/ping_{size}.txt"):
        m = re.search(r"size (\d+) mean ([\d.]+)us min ([\d.]+)us 50% ([\d.]+)us 90% ([\d.]+)us 99% ([\d.]+)us.*cnt (\d+)", line)
        if m:
            rows.append([float(x) for x in m.groups()])
    rows = rows[1:] or rows
    if not rows:
        return None
    med = lambda i: 2 * statistics.median(r[i] for r in rows)
    return {"p50": med(3), "p90": med(4), "p99": med(5), "rt_per_s": statistics.median(r[6] for r in rows)}

print()
print(f"{'round-trip latency (us)':<44}{'p50':>9}{'p90':>9}{'p99':>10}{'rt/s':>9}")
for name, size, label in (("BM_FapStream_pingpong", 320, "FapStream (raw, ~320 B)"),
                          ("BM_CodedStream_pingpong", 48, "CodedStream (20 B payload)")):
    b = ours.get(name)
    d = ddsperf(size)
    if b is None or "error_occurred" in b:
        print(f"{label}: our benchmark failed: {b and b.get('error_message')}")
        continue
    rt_s = 1e6 / b["real_time"] if b.get("time_unit") == "us" else float("nan")
    print(f"{'fap_transport ' + label:<44}{b['rtt_p50_us']:>9.1f}{b['rtt_p90_us']:>9.1f}{b['rtt_p99_us']:>10.1f}{rt_s:>9.0f}")
    if d is None:
        print(f"{'ddsperf size ' + str(size):<44} no output (see ddsperf)")
        continue
    print(f"{'ddsperf waitset size ' + str(size) + ' (2x)':<44}{d['p50']:>9.1f}{d['p90']:>9.1f}{d['p99']:>10.1f}{d['rt_per_s']:>9.0f}")
    print(f"{'  ratio ours / ddsperf':<44}{b['rtt_p50_us'] / d['p50']:>9.2f}{b['rtt_p90_us'] / d['p90']:>9.2f}{b['rtt_p99_us'] / d['p99']:>10.2f}")
PY
