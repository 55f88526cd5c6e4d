#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The test command (README, .ci/run): setup if needed, build with warnings as errors, check
# formatting, run ctest, run the unit suites again under AddressSanitizer + UndefinedBehaviorSanitizer.
# Usage: scripts/test.sh [ctest args...]
#   env: BUILD_DIR=build; FAP_SANITIZER_PASS=0 skips the sanitizer pass (its build is in
#   ${BUILD_DIR}-asan-ubsan)
set -euo pipefail
cd "$(dirname "$0")/.."
export BUILD_DIR=${BUILD_DIR:-build}
base_cmake_args="${CMAKE_ARGS:-} -DFAP_WERROR=ON -DFAP_BUILD_TESTS=ON"
CMAKE_ARGS="$base_cmake_args -DFAP_BUILD_BENCH=ON -DFAP_SANITIZE=" scripts/setup.sh
# Formatting is part of the contract (.clang-format): list what differs and fail, before the long passes.
git ls-files -z '*.cpp' '*.hpp' '*.c' '*.h' | xargs -0 clang-format --dry-run --Werror
# The Khronos glTF validator (npm) for the exported heads' test; without the registry it skips.
scripts/fetch_gltf_validator.sh || echo "test.sh: no glTF validator (npm failed): ArkitHead.* skip" >&2
# Hermetic rendering tests: no shader cache in $HOME.
export MESA_SHADER_CACHE_DISABLE=true
ctest --test-dir "$BUILD_DIR" --output-on-failure -j2 --timeout 300 "$@"

if [ "${FAP_SANITIZER_PASS:-1}" != 0 ]; then
  # Memory errors and undefined behaviour abort the test (-fno-sanitize-recover=all); leaks fail it
  # (but libOSMesa's own, tests/data/lsan_suppressions.txt).
  start=$SECONDS
  san_dir="${BUILD_DIR}-asan-ubsan"
  BUILD_DIR=$san_dir CMAKE_ARGS="$base_cmake_args -DFAP_BUILD_BENCH=OFF -DFAP_SANITIZE=address,undefined" \
    scripts/setup.sh
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    LSAN_OPTIONS="suppressions=$PWD/tests/data/lsan_suppressions.txt:print_suppressions=0" \
    ctest --test-dir "$san_dir" --output-on-failure -j2 --timeout 600 -L unit "$@"
  echo "test.sh: sanitizer pass (build + unit suites under ASan+UBSan) took $((SECONDS - start)) s"
fi
