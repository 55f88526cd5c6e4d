#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The closed loop (tools/eval/closed_loop.sh: render on the clone, track back, compare) over every
# real .fap under a folder, as one table: per file the r of open_jaw (3), the lip corners (6, 7,
# 53, 54), the brows (31-36) and the head (48-50), each the lowest r among the FAPs of its group
# that the file moves, and every FAP with a negative r. A group the file does not move is "-".
# Targets (printed, and the exit code): no negative r, and each moved group r >= 0.8. A FAP whose
# motion in the render is under the tracker's resolution (its standard deviation times its FAPU
# under 0.5 px, the FAPU in pixels from the tracker's neutral, the first row of recovered.csv;
# angles on a lever of ES0, an eyeball's 0.19 ES0) is listed apart, with its r, and left out of
# both: a vreng file's lips move 1-2 px in all, and their r is the tracker's noise. The strict
# count, every moved FAP included, is printed too.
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
  [ -n "${SKIP_LOOPS:-}" ] || tools/eval/closed_loop.sh "$f" "$out/$name" >"$out/$name.log" 2>&1 ||
    echo "closed_loop_real_faps: $f: the loop failed, see $out/$name.log" >&2
done
python3 - "$dir" "$out" "${files[@]}" <<'EOF'
import csv, json, os, sys
root, out, files = sys.argv[1], sys.argv[2], sys.argv[3:]
groups = [("open_jaw", [3]), ("lip corners", [6, 7, 53, 54]), ("brows", list(range(31, 37))),
          ("head", [48, 49, 50])]
FLOOR_PX = 0.5


NEEDED = ["fp3_5_x", "fp3_6_x", "fp3_5_y", "fp3_6_y", "fp3_1_y", "fp3_3_y", "fp3_2_y", "fp3_4_y",
          "fp9_15_y", "fp2_2_y", "fp8_3_x", "fp8_4_x"]


def fapu_px(recovered_csv):
    # The tracker's FAPU in pixels, as FaceTracker derives them from its neutral: the first row
    # (the frames before an --auto-init start are empty; none when no row has them all).
    with open(recovered_csv) as fh:
        r = next((row for row in csv.DictReader(fh) if all(row[k] for k in NEEDED)), None)
    if r is None:
        return {}
    v = lambda k: float(r[k])
    es = abs(v("fp3_5_x") - v("fp3_6_x"))
    return {"ES": es, "IRISD": 0.5 * (abs(v("fp3_1_y") - v("fp3_3_y")) + abs(v("fp3_2_y") - v("fp3_4_y"))),
            "ENS": abs(0.5 * (v("fp3_5_y") + v("fp3_6_y")) - v("fp9_15_y")),
            "MNS": abs(v("fp9_15_y") - v("fp2_2_y")), "MW": abs(v("fp8_3_x") - v("fp8_4_x")),
            "AU_head": es * 1e-5 * 1024, "AU_eyeball": 0.19 * es * 1e-5 * 1024}


def motion_px(n, fig, units):
    unit = fig.get("unit")
    if unit == "AU":
        unit = "AU_eyeball" if 23 <= n <= 26 else "AU_head"
    if fig.get("sd_ref") is None or unit not in units:
        return None
    return fig["sd_ref"] * units[unit] / 1024


print("| file | frames | " + " | ".join(g for g, _ in groups) +
      f" | negative r | under {FLOOR_PX} px (r) |")
print("|---|---|" + "---|" * len(groups) + "---|---|")
missed = 0
missed_strict = 0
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
    units = fapu_px(os.path.join(out, name, "recovered.csv"))
    # A FAP whose motion cannot be worked out (no neutral row, an unknown unit) is scored.
    motion = {n: motion_px(int(n), v, units) for n, v in faps.items()}
    under = {n for n, v in faps.items()
             if v["corr"] is not None and motion[n] is not None and motion[n] < FLOOR_PX}
    cells = []
    ok = ok_strict = True
    for _, members in groups:
        rs = [(faps[str(n)]["corr"], str(n) in under) for n in members
              if str(n) in faps and faps[str(n)]["corr"] is not None]
        seen = [r for r, low in rs if not low]
        if not rs:
            cells.append("-")
            continue
        ok_strict = ok_strict and min(r for r, _ in rs) >= 0.8
        if not seen:
            cells.append("(under)")
            continue
        cells.append(f"{min(seen):.2f}")
        ok = ok and min(seen) >= 0.8
    ordered = sorted(faps.items(), key=lambda kv: int(kv[0]))
    negative = [f"{n} ({v['corr']:.2f})" for n, v in ordered
                if v["corr"] is not None and v["corr"] < 0 and n not in under]
    low = [f"{n} ({v['corr']:.2f})" for n, v in ordered if n in under]
    ok = ok and not negative
    ok_strict = ok_strict and not any(v["corr"] is not None and v["corr"] < 0 for v in faps.values())
    missed += not ok
    missed_strict += not ok_strict
    print(f"| {rel} | {d['frames_paired']} | " + " | ".join(cells) + " | " +
          (", ".join(negative) or "none") + " | " + (", ".join(low) or "none") + " |")
scored = len(files) - short
print(f"\n{scored - missed} of {scored} files meet the targets (no negative r, each moved group >= 0.8) "
      f"on the FAPs that move {FLOOR_PX} px or more in the render; {scored - missed_strict} of {scored} "
      f"with every moved FAP; {short} of one frame left out")
sys.exit(3 if missed else 0)
EOF
