#!/usr/bin/env bash
# Split voxels against trilinear one level finer, from eight views instead of the sweep's one
# (docs/ACCURACY.md "Across views"): the study's camera turned about the vertical axis in 45°
# steps (svx-accuracy --azimuth), the CT-like phantoms and bonsai, CPU backend, 320×240. Per
# level k: the mean over the views of split(k)'s and trilinear(k − 1)'s RMSE and silhouette
# displacement, and in how many views split holds. Extra arguments go to every split build
# (e.g. --construction threshold --inner-resample dominant --inner-overlap 0 for the old one).
#
#   bench/accuracy_views.sh [--build DIR] [--out DIR] [-- SPLIT ARGS…]
#
# About 3 minutes on the 2-core machine. Writes $out/views.jsonl and prints the table.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$here/build"
out="$here/out/accuracy-views"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "accuracy_views.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
tool="$build/accuracy/svx-accuracy"
svx="$build/app/svx"
for t in "$tool" "$svx"; do
  [[ -x "$t" ]] || { echo "accuracy_views.sh: $t not built" >&2; exit 2; }
done
mkdir -p "$out/work"
results="$out/views.jsonl"
rm -f "$results"
inputs=()
for scene in ct-soft ct-soft-iso; do
  vol="$out/work/$scene.nhdr"
  [[ -f "$vol" && "$vol" -nt "$here/configs/synth/$scene.toml" ]] ||
    "$svx" synth "$here/configs/synth/$scene.toml" -o "$vol" >&2
  inputs+=("$vol")
done
inputs+=("$here/data/bonsai.nii.gz")
common=(--width 320 --height 240 --repeat 1 --brick-size 8 --kind intensity --no-planes
        --out "$results")
for vol in "${inputs[@]}"; do
  for az in 0 45 90 135 180 225 270 315; do
    echo "+ $(basename "$vol") azimuth $az" >&2
    # The two builds of one view run side by side (one per core).
    "$tool" volume "$vol" "${common[@]}" --work "$out/work/split" --azimuth "$az" \
      --recon split --tag views "$@" >/dev/null &
    "$tool" volume "$vol" "${common[@]}" --work "$out/work/linear" --azimuth "$az" \
      --recon linear --tag views >/dev/null
    wait
  done
done
/usr/bin/python3 - "$results" <<'PY'
import collections, json, os, statistics, sys
by = collections.defaultdict(dict)  # (input, recon, level) -> {azimuth: (rmse, sil)}
for line in open(sys.argv[1]):
    r = json.loads(line)
    name = os.path.basename(r["input"]).split(".")[0]
    for x in r["renders"]:
        if x["what"] == "level":
            by[(name, r["recon"], x["level"])][r["knobs"]["azimuth"]] = (x["rmse"], x["sil_mean"])
print("| input | k | split RMSE | trilinear(k−1) RMSE | holds (views) | split sil px | "
      "trilinear(k−1) sil px | holds (views) |")
print("|---|---|---|---|---|---|---|---|")
for name in dict.fromkeys(k[0] for k in by):
    for k in range(1, 8):
        s, t = by.get((name, "split", k)), by.get((name, "linear", k - 1))
        if not s or not t:
            continue
        views = [a for a in s if a in t]
        mean = lambda d, i: statistics.mean(d[a][i] for a in views)
        holds = lambda i: sum(s[a][i] <= t[a][i] for a in views)
        print(f"| {name} | {k} | {mean(s, 0):.4g} | {mean(t, 0):.4g} | {holds(0)}/{len(views)} | "
              f"{mean(s, 1):.3g} | {mean(t, 1):.3g} | {holds(1)}/{len(views)} |")
PY
