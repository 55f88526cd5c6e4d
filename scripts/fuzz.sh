#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds the libFuzzer targets (clang, ASan + UBSan) into build-fuzz/ and runs each for a bounded
# time, then prints per target: seconds run, executions, corpus size and crashes.
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET]     (default 120)
#   env: FUZZ_TARGETS="fuzz_gltf ..." (default: all), FUZZ_PARALLEL=N targets at once (default 1),
#        BUILD_DIR=build-fuzz, JOBS=2 (build jobs)
# A crash stops libFuzzer; the run then goes on with the time left (at most 20 restarts), so one
# bound finds several. Each crashing input is in BUILD_DIR/findings/<target>/; once fixed, keep it
# in tests/data/fuzz_regressions/<target>/ (ctest fuzz_regressions.<target> replays it).
# The corpus each target grows stays in BUILD_DIR/corpus/<target>/ and is reused by the next run.
# Exit: 0 when nothing crashed, 1 when something did, 2 on a usage error.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-120}
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || ((seconds < 1)); then
  echo "fuzz: error: SECONDS_PER_TARGET must be a whole number >= 1, got '$seconds'" >&2
  exit 2
fi
all_targets=(fuzz_fap_reader fuzz_fap_codec fuzz_init_boxes fuzz_texture_points fuzz_gltf)
read -r -a targets <<<"${FUZZ_TARGETS:-${all_targets[*]}}"
for t in "${targets[@]}"; do
  [[ " ${all_targets[*]} " == *" $t "* ]] ||
    { echo "fuzz: error: FUZZ_TARGETS: unknown target '$t' (expected ${all_targets[*]})" >&2; exit 2; }
done
parallel=${FUZZ_PARALLEL:-1}
[[ "$parallel" =~ ^[1-9][0-9]*$ ]] ||
  { echo "fuzz: error: FUZZ_PARALLEL must be >= 1, got '$parallel'" >&2; exit 2; }
build_dir=${BUILD_DIR:-build-fuzz}

# clang's libFuzzer runtime (Debian: libclang-rt-14-dev, only recommended by clang) must link.
fuzzer_links() {
  local tmp
  tmp=$(mktemp -d)
  printf '%s\n' '#include <cstddef>' '#include <cstdint>' \
    'extern "C" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }' >"$tmp/t.cpp"
  clang++ -fsanitize=fuzzer,address,undefined "$tmp/t.cpp" -o "$tmp/t" >/dev/null 2>&1
  local rc=$?
  rm -rf "$tmp"
  return $rc
}
if ! command -v clang++ >/dev/null || ! fuzzer_links; then
  echo "fuzz: clang++ -fsanitize=fuzzer does not link; installing clang and its runtime"
  scripts/setup.sh --no-build --with-fuzz
  fuzzer_links || { echo "fuzz: error: clang++ -fsanitize=fuzzer still does not link" >&2; exit 1; }
fi

# Warnings are the gcc build's business (clang's -Wconversion adds -Wsign-conversion).
CC=clang CXX=clang++ cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFAP_FUZZ=ON \
  -DFAP_SANITIZE=address,undefined -DFAP_BUILD_BENCH=OFF -DFAP_WERROR=OFF >/dev/null
cmake --build "$build_dir" -j"${JOBS:-2}" --target "${targets[@]}"

# Seeds: the small inputs kept in tests/fuzz/corpus, and the real .fap files of ../shared/data.
seed_dirs() {
  echo "tests/fuzz/corpus/$1"
  if [ "$1" = fuzz_fap_reader ] && [ -d ../shared/data/fap ]; then
    find ../shared/data/fap -mindepth 1 -maxdepth 1 -type d
  fi
}

# Runs target $1 for $seconds in all, restarting after each crash; writes its summary line.
run_target() {
  local t=$1 corpus=$build_dir/corpus/$1 findings=$build_dir/findings/$1
  local log=$build_dir/logs/$1.log summary=$build_dir/logs/$1.summary
  mkdir -p "$corpus" "$findings" "$(dirname "$log")"
  : >"$log"
  local start=$SECONDS left=$seconds execs=0 crashes=0 runs=0 n
  mapfile -t seeds < <(seed_dirs "$t")
  while ((left > 0 && runs <= 20)); do
    local before
    before=$(find "$findings" -type f | wc -l)
    # -timeout: one input over 10 s is a hang; -rss_limit_mb: 2 GB is an out-of-memory finding.
    "$build_dir/bin/$t" -max_total_time="$left" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$findings/" "$corpus" "${seeds[@]}" >"$log.run" 2>&1 || true
    n=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log.run" | grep -o '[0-9]*$' || true)
    execs=$((execs + ${n:-0}))
    cat "$log.run" >>"$log"
    rm -f "$log.run"
    crashes=$((crashes + $(find "$findings" -type f | wc -l) - before))
    echo "--- run $runs ended after $((SECONDS - start)) s" >>"$log"
    runs=$((runs + 1))
    left=$((seconds - (SECONDS - start)))
    # A finding that is not a new file (libFuzzer failed to start) would spin: stop.
    (($(find "$findings" -type f | wc -l) > before)) || break
  done
  printf '%-20s %8d %12d %8d %8d\n' "$t" $((SECONDS - start)) "$execs" \
    "$(find "$corpus" -type f | wc -l)" "$crashes" >"$summary"
}

echo "fuzz: ${targets[*]}, $seconds s each, $parallel at a time (logs in $build_dir/logs/)"
running=0
for t in "${targets[@]}"; do
  run_target "$t" &
  running=$((running + 1))
  if ((running >= parallel)); then
    wait -n
    running=$((running - 1))
  fi
done
wait

printf '%-20s %8s %12s %8s %8s\n' target seconds executions corpus crashes
total_crashes=0
for t in "${targets[@]}"; do
  cat "$build_dir/logs/$t.summary"
  total_crashes=$((total_crashes + $(awk '{print $5}' "$build_dir/logs/$t.summary")))
done
if ((total_crashes > 0)); then
  echo "fuzz: $total_crashes finding(s) in $build_dir/findings/ (reproduce: $build_dir/bin/TARGET FILE)"
  exit 1
fi
