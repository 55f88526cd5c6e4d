#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# A hostile but fair user's pass over the five programs: each case is a command line that must be
# refused (or must work) in a stated way. Every case checks its exit code (never a crash), that
# the error is one line naming its program, that no input changed (sha256 before and after), that
# no special file was replaced, and that no NAME.partial-* file is left. Prints one line a case and
# the counts; exit 1 when any case fails. The error must come first: no library's own log line before it.
# Usage: tools/eval/hostile_pass.sh BUILD_DIR [WORK_DIR]   (exit 77 without the shared data)
set -uo pipefail
build=$(cd "$1" && pwd)
work=${2:-$(mktemp -d)}
repo=$(cd "$(dirname "$0")/../.." && pwd)
data=$repo/../shared/data
[ -f "$data/video/franck.webm" ] || { echo "hostile_pass: no shared data at $data" >&2; exit 77; }
bin=$build/bin
export CYCLONEDDS_URI=file://$repo/tests/data/cyclonedds_loopback.xml
export MESA_SHADER_CACHE_DISABLE=true LP_NUM_THREADS=1
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1

# The user's files: a real animation, a short video, the clone's photo and points, a model, boxes.
cp "$data/fap/xface-new/joy.fap" j.fap
"$bin/tracker_node" --input "$data/video/franck.webm" --auto-init --max-frames 10 --init-out boxes.json \
  --points-out points.json --fap-out t.fap --log-level error || exit 1
cp points_neutral.png photo.png
"$bin/player_node" --fap t.fap --out x.mp4 --size 160x120 --log-level error || exit 1
"$bin/player_node" --export-model h.glb --log-level error || exit 1
# Special files of the pass's own (never the system's /dev/null: a writer that renames over its
# output would replace it): a null and a full device made with mknod (root only), a FIFO, a link.
specials() {
  rm -rf fifo link.fap null full
  mkfifo fifo
  ln -s j.fap link.fap
  if [ "$(id -u)" -eq 0 ]; then mknod -m 666 null c 1 3 && mknod -m 666 full c 1 7; fi
}
specials
have_devices=0; [ -c null ] && have_devices=1
mkdir folder.mp4 folder.json ro && chmod 555 ro
inputs=(j.fap t.fap x.mp4 photo.png points.json h.glb boxes.json)
digest() { sha256sum "${inputs[@]}" 2>/dev/null; stat -c '%F' fifo link.fap; ((have_devices)) && stat -c '%F' null full; }
before=$(digest)

mkdir pristine && cp "${inputs[@]}" pristine/
pass=0 fail=0
# case EXPECTED_RC PROGRAM ARGS... : the command must exit EXPECTED_RC ("0", "1", "2", "1|2"),
# with nothing lost; stdout goes to $STDOUT (default: captured).
case_() {
  local expect=$1; shift
  local out rc
  if [ -n "${STDOUT:-}" ]; then
    out=$(timeout 120 "$bin/$@" 2>&1 >"$STDOUT" </dev/null); rc=$?
  else
    out=$(timeout 120 "$bin/$@" 2>&1 </dev/null); rc=$?
  fi
  local why=""
  [[ "|$expect|" == *"|$rc|"* ]] || why="exit $rc, expected $expect"
  if [ "$rc" -ne 0 ] && [ -z "$why" ]; then
    # The error is the program's own line, with no library's log line before it.
    local noise; noise=$(printf '%s\n' "$out" | sed '/: error: /,$d' | grep -v "^$1: " | grep -v '^\s*$' | head -1)
    [ -z "$noise" ] || why="a line before the error: $noise"
    printf '%s\n' "$out" | grep -q "^$1: error: " || why="${why:+$why; }no '$1: error: ...' line"
  fi
  local now; now=$(digest)
  if [ "$now" != "$before" ]; then
    why="${why:+$why; }an input or special file changed"
    cp pristine/* .
    specials
  fi
  local partial; partial=$(find . -name '*.partial-*' | head -1)
  [ -z "$partial" ] || { why="${why:+$why; }left $partial"; find . -name '*.partial-*' -exec rm -rf {} +; }
  if [ -z "$why" ]; then pass=$((pass + 1)); echo "ok   $*"
  else fail=$((fail + 1)); echo "FAIL $* : $why"; printf '%s\n' "$out" | tail -3 | sed 's/^/     /'; fi
}

# Outputs against inputs, by name and by identity.
case_ 2 player_node --fap j.fap --out o.mp4 --stats-json j.fap
case_ 2 player_node --fap j.fap --out o.mp4 --stats-json ./j.fap
case_ 2 player_node --fap j.fap --out o.mp4 --stats-json link.fap
case_ 2 player_node --fap t.fap --out o.mp4 --texture photo.png --texture-points points.json --stats-json photo.png
case_ 2 player_node --fap t.fap --out o.mp4 --texture photo.png --texture-points points.json --stats-json points.json
case_ 2 player_node --fap j.fap --out o.mp4 --model h.glb --stats-json h.glb
case_ 2 player_node --fap j.fap --out j.fap
case_ 2 player_node --fap j.fap --out o.mp4 --stats-json o.mp4
case_ 2 side_by_side x.mp4 x.mp4 --out x.mp4
case_ 2 compare_fap j.fap t.fap --json j.fap
case_ 2 tracker_node --input "$data/video/franck.webm" --init boxes.json --max-frames 3 --track-out boxes.json
case_ 2 tracker_node --input "$data/video/franck.webm" --init boxes.json --max-frames 3 --stats-json boxes.json
case_ 2 tracker_node --input "$data/video/franck.webm" --init boxes.json --max-frames 3 --points-out p.json --track-out p_neutral.png
case_ 2 tracker_node --input "$data/video/franck.webm" --init boxes.json --max-frames 3 --fap-out a.fap --track-out a.fap
case_ 2 fap_tool encode j.fap j.fap
case_ 2 fap_tool decode j.fap j.fap
# Outputs that are folders or in missing folders: refused before any work.
case_ "1|2" player_node --fap j.fap --out folder.mp4
case_ "1|2" player_node --fap j.fap --out o.mp4 --stats-json folder.json
case_ "1|2" player_node --fap j.fap --out missing/dir/o.mp4
case_ "1|2" tracker_node --input "$data/video/franck.webm" --init boxes.json --overlay folder.mp4
case_ "1|2" side_by_side x.mp4 x.mp4 --out folder.mp4
# A read-only folder (root writes into one anyway: only without root).
if [ "$(id -u)" -ne 0 ]; then
  case_ "1|2" player_node --fap j.fap --out ro/o.mp4
  case_ "1|2" tracker_node --input "$data/video/franck.webm" --init boxes.json --fap-out ro/a.fap
  case_ "1|2" side_by_side x.mp4 x.mp4 --out ro/s.mp4
  case_ "1|2" fap_tool encode j.fap ro/j.fapc
fi
# Special files as outputs: written through, never replaced.
if ((have_devices)); then
  case_ 0 player_node --fap j.fap --out o_null.mp4 --size 64x48 --stats-json null --log-level error
  case_ 0 fap_tool encode j.fap null
  case_ 1 fap_tool encode j.fap full
fi
STDOUT=/dev/full case_ 1 fap_tool info j.fap
# Bad input files and values.
printf 'not a fap\n' > bad.fap
printf '2.1 x 1e-300 2\n' > tiny_fps.fap
printf '2.1 x 0 2\n' > zero_fps.fap
printf '2.1 x nan 2\n' > nan_fps.fap
printf '2.1 \033]0;pwned\007 25 1\n' > escape.fap
case_ 1 player_node --fap bad.fap --out o.mp4
case_ 1 player_node --fap tiny_fps.fap --out o.mp4
case_ 1 player_node --fap zero_fps.fap --out o.mp4
case_ 1 player_node --fap nan_fps.fap --out o.mp4
case_ 1 fap_tool info tiny_fps.fap
case_ 1 fap_tool info escape.fap
case_ 1 tracker_node --input tiny_fps.fap --publish
case_ 1 player_node --fap folder.json --out o.mp4
case_ 1 player_node --fap fifo_missing.fap --out o.mp4
case_ 1 player_node --fap j.fap --out o.mp4 --texture j.fap --texture-points points.json
case_ "1|2" player_node --fap j.fap --out o.mp4 --model j.fap
case_ 1 tracker_node --input j.fap.missing --auto-init --fap-out a.fap
case_ 1 tracker_node --input x.mp4 --init j.fap --fap-out a.fap
case_ 1 side_by_side x.mp4 j.fap --out s.mp4
case_ 1 compare_fap j.fap bad.fap
# Usage errors: exit 2 and one line.
case_ 2 player_node --live --face-id "a b" --out o.mp4
case_ 2 player_node --fap j.fap --out o.webm
case_ 2 player_node --fap j.fap --out o.mp4 --size 0x0
case_ 2 player_node --fap j.fap --out o.mp4 --msaa 3
case_ 2 tracker_node --input x.mp4
case_ 2 tracker_node --input x.mp4 --auto-init --fap-out a.fap --fap-quant 99
case_ 2 tracker_node --input x.mp4 --auto-init --fap-out a.fap --face-id ""
case_ 2 compare_fap
case_ 2 compare_fap j.fap
case_ 2 compare_fap j.fap t.fap --bogus
case_ 2 fap_tool
case_ 2 fap_tool encode
case_ 2 side_by_side x.mp4
case_ 2 player_node --export-model h2.glb --fap j.fap
# Security files: a key of another identity.
if "$repo/scripts/make_security.sh" pki >/dev/null 2>&1; then
  mkdir mixed && cp pki/tracker/* mixed/ && cp pki/player/identity_key.pem mixed/
  case_ "1|2" tracker_node --input j.fap --publish --secure mixed
fi
# An upside-down video with the upright boxes, boxes of another size.
"$bin/player_node" --fap j.fap --out big.mp4 --size 720x576 --log-level error 2>/dev/null
case_ 1 tracker_node --input big.mp4 --init boxes.json --fap-out a.fap

echo "hostile_pass: $pass passed, $fail failed ($((pass + fail)) cases)"
((fail == 0))
