#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The test command (README, .ci/run): setup if needed, build with warnings as errors, run ctest,
# check formatting.
# Usage: scripts/test.sh [ctest args...]     (env: BUILD_DIR=build)
set -euo pipefail
cd "$(dirname "$0")/.."
export BUILD_DIR=${BUILD_DIR:-build}
export CMAKE_ARGS="${CMAKE_ARGS:-} -DFAP_WERROR=ON -DFAP_BUILD_TESTS=ON -DFAP_BUILD_BENCH=ON"
scripts/setup.sh
# Hermetic rendering tests: no shader cache in $HOME.
export MESA_SHADER_CACHE_DISABLE=true
ctest --test-dir "$BUILD_DIR" --output-on-failure -j2 --timeout 300 "$@"
# Formatting is part of the contract (.clang-format): list what differs, fail if anything does.
git ls-files -z '*.cpp' '*.hpp' '*.c' '*.h' | xargs -0 clang-format --dry-run --Werror
