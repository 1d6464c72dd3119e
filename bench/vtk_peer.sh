#!/usr/bin/env bash
# The CPU backend against VTK 9's CPU ray caster (issue 16), side by side on this machine:
# data/bonsai.nii.gz (256³ u8) at 512 × 512, the database's default transfer function, shading,
# the camera of configs/scenes/bonsai.toml —
#   VTK    bench/vtk_cpu_peer.py: vtkFixedPointVolumeRayCastMapper, 0.5-voxel steps, trilinear,
#          2 threads, camera turning 0.5° a frame (median of FRAMES frames);
#   split  svx-render on the split-voxel database, pixel tolerance 1 (steady: median of frames
#          2.. of --repeat, bricks resident);
#   trilinear  svx-render on the full-resolution linear grid pyramid (--reconstruction linear,
#          tolerance 0.5: the finest level), 0.5-cell steps.
# ROUNDS rounds, each running the three in turn, so load from other processes falls on all
# three alike; reports per-round and median frame times and the ratios of frame rates
# (targets: split ≥ 2 × VTK, trilinear ≥ VTK). Needs python3-vtk9 python3-nibabel xvfb
# (scripts/install-deps.sh --bench).
#
#   bench/vtk_peer.sh            env: BUILD (./build), OUT (./out/vtk-peer), ROUNDS (3), FRAMES (6),
#                                     SIZE (512), SPLIT_TOL (1), LINEAR_TOL (0.5), BASELINE (another
#                                     build tree, e.g. of an earlier commit: its svx-render runs
#                                     in the same rounds, for a before / after)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${BUILD:-$ROOT/build}
OUT=${OUT:-$ROOT/out/vtk-peer}
ROUNDS=${ROUNDS:-3}
FRAMES=${FRAMES:-6}
SIZE=${SIZE:-512}
SPLIT_TOL=${SPLIT_TOL:-1}
LINEAR_TOL=${LINEAR_TOL:-0.5}
BASELINE=${BASELINE:-}
PY=/usr/bin/python3  # Debian's, with python3-vtk9 (not a virtual environment's)
mkdir -p "$OUT"
cd "$ROOT"
$PY -c "import vtk, nibabel" 2>/dev/null ||
  { echo "vtk_peer: needs python3-vtk9 python3-nibabel (scripts/install-deps.sh --bench)" >&2; exit 2; }
command -v xvfb-run >/dev/null || { echo "vtk_peer: needs xvfb (xvfb-run)" >&2; exit 2; }

for r in split linear; do
  db=$OUT/bonsai-$r.svxdb
  [[ -f $db ]] || "$BUILD/app/svx-build" -c configs/bonsai.toml --reconstruction "$r" -q --overwrite -o "$db"
done
sed -e "s|^database = .*|database = \"$OUT/bonsai-split.svxdb\"|" configs/scenes/bonsai.toml >"$OUT/scene.toml"

: >"$OUT/rounds.jsonl"
rm -f "$OUT/base-split.json" "$OUT/base-trilinear.json"  # an earlier run's BASELINE rows
for round in $(seq "$ROUNDS"); do
  vtk=$(xvfb-run -a -s "-screen 0 1024x768x24" $PY bench/vtk_cpu_peer.py data/bonsai.nii.gz "$SIZE" "$SIZE" "$FRAMES" "$OUT/vtk.png")
  "$BUILD/app/svx-render" "$OUT/scene.toml" --width "$SIZE" --height "$SIZE" --effects shading \
    --tolerance "$SPLIT_TOL" --repeat $((FRAMES + 1)) -o "$OUT/split.png" --stats "$OUT/split.json" >>"$OUT/log.txt" 2>&1
  "$BUILD/app/svx-render" "$OUT/scene.toml" --database "$OUT/bonsai-linear.svxdb" --reconstruction linear \
    --width "$SIZE" --height "$SIZE" --effects shading --tolerance "$LINEAR_TOL" --repeat $((FRAMES + 1)) \
    -o "$OUT/trilinear.png" --stats "$OUT/trilinear.json" >>"$OUT/log.txt" 2>&1
  if [[ -n $BASELINE ]]; then
    "$BASELINE/app/svx-render" "$OUT/scene.toml" --width "$SIZE" --height "$SIZE" --effects shading \
      --tolerance "$SPLIT_TOL" --repeat $((FRAMES + 1)) -o "$OUT/base-split.png" --stats "$OUT/base-split.json" >>"$OUT/log.txt" 2>&1
    "$BASELINE/app/svx-render" "$OUT/scene.toml" --database "$OUT/bonsai-linear.svxdb" --reconstruction linear \
      --width "$SIZE" --height "$SIZE" --effects shading --tolerance "$LINEAR_TOL" --repeat $((FRAMES + 1)) \
      -o "$OUT/base-trilinear.png" --stats "$OUT/base-trilinear.json" >>"$OUT/log.txt" 2>&1
  fi
  $PY - "$OUT" "$round" "$vtk" <<'PY' | tee -a "$OUT/rounds.jsonl"
import json, statistics, sys
out, rnd, vtk = sys.argv[1], int(sys.argv[2]), sys.argv[3].split()
v = dict(zip(vtk[0::2], map(float, vtk[1::2])))
def steady(name):
    fr = json.load(open(f"{out}/{name}.json"))["frames"]
    return statistics.median(f["frame_ms"] for f in fr[1:]) / 1e3, fr[0]["cut"]["brick_leaves"]
split, sb = steady("split"); tri, tb = steady("trilinear")
row = {"round": rnd, "vtk_s": v["median_s"], "vtk_first_s": v["vtk_first_s"], "split_s": split,
       "trilinear_s": tri, "split_bricks": sb, "trilinear_bricks": tb,
       "split_vs_vtk": v["median_s"] / split, "trilinear_vs_vtk": v["median_s"] / tri}
import os
if os.path.exists(f"{out}/base-split.json"):
    row["baseline_split_s"] = steady("base-split")[0]; row["baseline_trilinear_s"] = steady("base-trilinear")[0]
    row["baseline_split_vs_vtk"] = v["median_s"] / row["baseline_split_s"]
    row["baseline_trilinear_vs_vtk"] = v["median_s"] / row["baseline_trilinear_s"]
print(json.dumps(row))
PY
done
$PY - "$OUT" <<'PY'
import json, statistics, sys
out = sys.argv[1]
rows = [json.loads(l) for l in open(f"{out}/rounds.jsonl")]
med = lambda k: statistics.median(r[k] for r in rows)
keys = ["vtk_s", "split_s", "trilinear_s", "split_vs_vtk", "trilinear_vs_vtk"]
keys += [k for k in ("baseline_split_s", "baseline_trilinear_s", "baseline_split_vs_vtk", "baseline_trilinear_vs_vtk") if k in rows[0]]
s = {k: med(k) for k in keys}
s["rounds"] = len(rows)
json.dump(s, open(f"{out}/summary.json", "w"), indent=1)
print(f"vtk_peer: median of {len(rows)} rounds: VTK {s['vtk_s']:.3f} s, split {s['split_s']:.3f} s "
      f"({s['split_vs_vtk']:.2f}x VTK's frame rate; target 2), trilinear {s['trilinear_s']:.3f} s "
      f"({s['trilinear_vs_vtk']:.2f}x; target 1)")
if "baseline_split_s" in s:
    print(f"vtk_peer: baseline build: split {s['baseline_split_s']:.3f} s ({s['baseline_split_vs_vtk']:.2f}x), "
          f"trilinear {s['baseline_trilinear_s']:.3f} s ({s['baseline_trilinear_vs_vtk']:.2f}x)")
PY
