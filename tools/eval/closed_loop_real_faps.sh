#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The closed loop (tools/eval/closed_loop.sh: render on the clone, track back, compare) over every
# real .fap under a folder, as one table: per file the r of open_jaw (3), the lip corners (6, 7,
# 53, 54), the brows (31-36) and the head (48-50), each the lowest r among the FAPs of its group
# that the file moves, and every FAP with a negative r. A group the file does not move is "-".
# Targets (printed, and the exit code): no negative r, and each moved group r >= 0.8.
# Usage: tools/eval/closed_loop_real_faps.sh [FAP_DIR] [OUT_DIR]
# env: BUILD_DIR=build, SIZE=360x288, CLIP (the clone's face; see closed_loop.sh)
# Exit 0 when every file meets the targets, 3 when one misses, 77 without FAP_DIR.
set -euo pipefail
cd "$(dirname "$0")/../.."
dir=${1:-../shared/data/fap}
out=${2:-out/closed_loop_real_faps}
[ -d "$dir" ] || { echo "closed_loop_real_faps: skipped: no folder '$dir'" >&2; exit 77; }
mkdir -p "$out"
mapfile -t files < <(find "$dir" -name '*.fap' | sort)
[ "${#files[@]}" -gt 0 ] || { echo "closed_loop_real_faps: error: no .fap under '$dir'" >&2; exit 2; }
for f in "${files[@]}"; do
  name=$(realpath --relative-to="$dir" "$f" | tr '/ ' '__')
  name=${name%.fap}
  tools/eval/closed_loop.sh "$f" "$out/$name" >"$out/$name.log" 2>&1 ||
    echo "closed_loop_real_faps: $f: the loop failed, see $out/$name.log" >&2
done
python3 - "$dir" "$out" "${files[@]}" <<'EOF'
import json, os, sys
root, out, files = sys.argv[1], sys.argv[2], sys.argv[3:]
groups = [("open_jaw", [3]), ("lip corners", [6, 7, 53, 54]), ("brows", list(range(31, 37))),
          ("head", [48, 49, 50])]
print("| file | frames | " + " | ".join(g for g, _ in groups) + " | negative r |")
print("|---|---|" + "---|" * len(groups) + "---|")
missed = 0
short = 0
for f in files:
    rel = os.path.relpath(f, root)
    name = rel.replace("/", "_").replace(" ", "_")[:-4]
    try:
        d = json.load(open(os.path.join(out, name, "compare.json")))
    except (OSError, ValueError):
        print(f"| {rel} | loop failed |" + " |" * len(groups) + " |")
        missed += 1
        continue
    faps = d.get("faps", {})  # absent (or all undefined) when fewer than two frames pair up
    if not faps or d["frames_paired"] < 2:
        print(f"| {rel} | {d['frames_paired']} |" + " - |" * len(groups) + " (too short to move) |")
        short += 1
        continue
    cells = []
    ok = True
    for _, members in groups:
        rs = [faps[str(n)]["corr"] for n in members
              if str(n) in faps and faps[str(n)]["corr"] is not None]
        if not rs:
            cells.append("-")
            continue
        cells.append(f"{min(rs):.2f}")
        ok = ok and min(rs) >= 0.8
    negative = [f"{n} ({v['corr']:.2f})" for n, v in sorted(faps.items(), key=lambda kv: int(kv[0]))
                if v["corr"] is not None and v["corr"] < 0]
    ok = ok and not negative
    missed += not ok
    print(f"| {rel} | {d['frames_paired']} | " + " | ".join(cells) + " | " +
          (", ".join(negative) or "none") + " |")
print(f"\n{len(files) - missed - short} of {len(files) - short} files meet the targets (no negative r, each moved "
      f"group >= 0.8); {short} of one frame left out")
sys.exit(3 if missed else 0)
EOF
