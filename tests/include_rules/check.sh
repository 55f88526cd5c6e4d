#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds each include probe (NAME:pass|fail:HEADER) and checks that it compiles when allowed and
# fails with HEADER not found when forbidden. Usage: check.sh BUILD_DIR PROBE...
set -uo pipefail
build=$1; shift
failures=0
for probe in "$@"; do
  IFS=: read -r name expect header <<<"$probe"
  out=$(cmake --build "$build" --target "$name" 2>&1); rc=$?
  if [ "$expect" = pass ]; then
    if [ $rc -eq 0 ]; then echo "ok   $name: \"$header\" compiles"
    else echo "FAIL $name: \"$header\" should compile:"; echo "$out" | tail -5; failures=$((failures + 1)); fi
  elif [ $rc -ne 0 ] && grep -qF "$header: No such file or directory" <<<"$out"; then
    echo "ok   $name: \"$header\" is not visible"
  else
    echo "FAIL $name: \"$header\" should not be visible (exit $rc):"; echo "$out" | tail -5
    failures=$((failures + 1))
  fi
done
exit $((failures > 0))
