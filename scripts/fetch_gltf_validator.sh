#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The Khronos glTF validator (npm gltf-validator) into .cache/npm/, for the test that checks
# fap_arkit_head's output (ctest ArkitHead.*; it skips without it). Idempotent; needs npm.
set -euo pipefail
cd "$(dirname "$0")/.."
version=2.0.0-dev.3.10
if [ -f .cache/npm/node_modules/gltf-validator/package.json ] &&
  grep -q "\"version\": \"$version\"" .cache/npm/node_modules/gltf-validator/package.json; then
  echo "fetch_gltf_validator: gltf-validator $version already in .cache/npm"
  exit 0
fi
mkdir -p .cache/npm
npm install --no-audit --no-fund --prefix .cache/npm "gltf-validator@$version"
