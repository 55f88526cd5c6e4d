#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Makes a fresh Debian 12 machine ready for fapcast: installs the packages, then configures and builds.
# Idempotent: packages already present are not reinstalled; the build is configured again and
# built incrementally.
# Usage: scripts/setup.sh [--no-build] [--with-dlib] [--with-fuzz] [--with-valgrind]
# (env: BUILD_DIR=build, BUILD_TYPE=Release, CMAKE_ARGS=...). --with-dlib adds dlib and its
# 68-point model, for the eval_robustness_dlib comparison only (never a dependency of fapcast).
# --with-fuzz adds clang and its libFuzzer runtime, for scripts/fuzz.sh only. --with-valgrind adds
# valgrind, for tests/bench/render_work.sh only (instructions per player frame).
set -euo pipefail
cd "$(dirname "$0")/.."

build=1
with_dlib=0
with_fuzz=0
with_valgrind=0
for arg in "$@"; do
  case "$arg" in
    --no-build) build=0 ;;
    --with-dlib) with_dlib=1 ;;
    --with-fuzz) with_fuzz=1 ;;
    --with-valgrind) with_valgrind=1 ;;
    *) echo "setup: error: unknown option '$arg' (expected --no-build, --with-dlib, --with-fuzz or --with-valgrind)" >&2
       exit 2 ;;
  esac
done

packages=(
  build-essential cmake ninja-build pkg-config
  libopencv-dev opencv-data libavcodec-dev libeigen3-dev cyclonedds-dev cyclonedds-tools
  libtinygltf-dev libosmesa6-dev libmeshoptimizer-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libbenchmark-dev clang-format
  ccache  # rebuilds after a branch switch or in a second checkout reuse the objects
  openssl  # scripts/make_security.sh: the test PKI for --secure (DDS Security)
  libssl-dev  # libcrypto: --secure checks the identity's key and certificate before DDS starts
  iproute2 nftables jq  # scripts/two_hosts.sh (namespaces, a veth pair, random loss), JSON in scripts
  libfastrtps-dev fastddsgen fastdds-tools  # tests/interop: another vendor's DDS (eProsima Fast DDS) reads and writes our topics
  libcpp-httplib-dev ffmpeg chromium-headless-shell  # player_node --serve (HTTP), its tests' real clients (ffprobe/ffmpeg, headless Chromium)
  liblo-dev liblo-tools  # fap_bridge's OSC (VMC) and its tests' foreign client (oscdump, oscsendfile)
)
# npm fetches the demo's sample clip; Debian's npm conflicts with a nodejs that already bundles one.
command -v npm >/dev/null || packages+=(npm)
((with_dlib)) && packages+=(libdlib-dev libdlib-data)
# libFuzzer's runtime is only a Recommends of clang's packages.
((with_fuzz)) && packages+=(clang libclang-rt-14-dev)
((with_valgrind)) && packages+=(valgrind)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if ((${#missing[@]})); then
  echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "setup: error: need root or sudo to install packages" >&2; exit 1; }
    sudo_cmd=(sudo)
  fi
  "${sudo_cmd[@]}" apt-get update -q
  "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}"
else
  echo "setup: all ${#packages[@]} packages present"
fi

((build)) || exit 0

build_dir=${BUILD_DIR:-build}
# Configured every time (a no-op when nothing changed), so the flags asked for are the flags built
# with, also in an old build folder.
# shellcheck disable=SC2086
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" ${CMAKE_ARGS:-}
cmake --build "$build_dir" -j"$(nproc)"
