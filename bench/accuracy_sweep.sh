#!/usr/bin/env bash
# The accuracy sweep (docs/ACCURACY.md, ARCHITECTURE §5): every accuracy knob — N, M, separation
# threshold, Lloyd cap vs exact 2-means, octree level / pixel tolerance, reconstruction
# (split / nearest / trilinear), effects — each with build time, database bytes, frame time and
# error against the exact analytic render; then the paper's claims on the real volumes of data/.
# Writes out/accuracy/results.jsonl and regenerates docs/ACCURACY.md (between its GENERATED
# markers) and docs/accuracy/*.png with bench/accuracy_sweep.py.
#
#   bench/accuracy_sweep.sh [--build DIR] [--dims 128] [--width 320] [--height 240]
#                           [--repeat 3] [--no-real] [--real-only] [--out DIR] [--no-report]
#
# Default: 128³ scenes, 320×240 frames, the three real volumes: about 70 s on 2 cores (measured).
# Every figure in docs/ACCURACY.md names this command (with its sizes).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$here/build-accuracy"
dims=128
width=320
height=240
repeat=3
real=1
scenes=1
report=1
out="$here/out/accuracy"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --dims) dims="$2"; shift 2 ;;
    --width) width="$2"; shift 2 ;;
    --height) height="$2"; shift 2 ;;
    --repeat) repeat="$2"; shift 2 ;;
    --no-real) real=0; shift ;;
    --real-only) scenes=0; shift ;;
    --no-report) report=0; shift ;;
    --out) out="$2"; shift 2 ;;
    *) echo "accuracy_sweep.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done

tool="$build/accuracy/svx-accuracy"
[[ -x "$tool" ]] || { echo "accuracy_sweep.sh: $tool not built (ninja -C $build svx-accuracy)" >&2; exit 2; }
mkdir -p "$out"
results="$out/results.jsonl"
work="$out/work"
if [[ $scenes == 1 ]]; then rm -f "$results"; fi
start=$(date +%s)
common=(--width "$width" --height "$height" --work "$work" --out "$results")
run() { echo "+ svx-accuracy $*" >&2; "$tool" "$@"; }

if [[ $scenes == 1 ]]; then
  for scene in labels intensity; do
    s=(scene --scene "$scene" --dims "$dims" --repeat "$repeat" "${common[@]}")
    # Reconstruction × level × pixel tolerance (the baselines: nearest / linear pyramids).
    run "${s[@]}" --tag base --recon split,nearest,linear --tolerances 0.5,1,2,4,8 \
      --png-dir "$out/png"
    # Effects: frame-time cost of each effect set on the split leaves.
    run "${s[@]}" --tag effects --recon split --no-levels --no-planes \
      --effects none,shading,specular,shading+specular,fog,boundary,shading+specular+fog+boundary
    # N and M.
    run "${s[@]}" --tag N4 --recon split -N 4
    run "${s[@]}" --tag N4-linear --recon linear -N 4 --no-planes
    run "${s[@]}" --tag M0 --recon split -M 0 --png-dir "$out/png"
    run "${s[@]}" --tag M1 --recon split -M 1
    # The inner levels' M (default 0): the paper's M = 2 at every level, and 1.
    run "${s[@]}" --tag inner2 --recon split --inner-overlap 2 --png-dir "$out/png"
    run "${s[@]}" --tag inner1 --recon split --inner-overlap 1
    if [[ $scene == intensity ]]; then
      # Separation threshold (paper: 10 on 8-bit data) and the 2-means solver.
      for t in 2 5 20 40 80; do run "${s[@]}" --tag "threshold$t" --recon split --threshold "$t"; done
      for i in 1 2 4; do run "${s[@]}" --tag "lloyd$i" --recon split --iterations "$i"; done
      run "${s[@]}" --tag exact --recon split --solver exact
    fi
  done
fi

if [[ $real == 1 ]]; then
  v=("${common[@]}" --repeat 1 --recon split,nearest,linear --tag real --tolerances 1)
  run volume "$here/data/bonsai.nii.gz" "${v[@]}" --kind intensity
  run volume "$here/data/frogtissue.mhd" "${v[@]}" --kind label --extinction 0.05
  run volume "$here/data/torsoLabel.nii.gz" "${v[@]}" --kind label --extinction 0.05
  # M = 0 everywhere, and the paper's M = 2 at every level, on the real volumes.
  for variant in "real-M0 -M 0" "real-inner2 --inner-overlap 2"; do
    read -r tag flag value <<<"$variant"
    m=("${common[@]}" --repeat 1 --recon split "$flag" "$value" --tag "$tag")
    run volume "$here/data/bonsai.nii.gz" "${m[@]}" --kind intensity
    run volume "$here/data/frogtissue.mhd" "${m[@]}" --kind label --extinction 0.05
    run volume "$here/data/torsoLabel.nii.gz" "${m[@]}" --kind label --extinction 0.05
  done
  # The renderer's default cut (constant nodes never refined), as svx-render draws them.
  d=("${common[@]}" --repeat 1 --recon split,nearest,linear --tag real-default --keep-constant-leaves
     --no-levels --tolerances 1)
  run volume "$here/data/frogtissue.mhd" "${d[@]}" --kind label --extinction 0.05
  run volume "$here/data/torsoLabel.nii.gz" "${d[@]}" --kind label --extinction 0.05
  run scene --scene labels --dims "$dims" --repeat "$repeat" "${common[@]}" --tag default-cut \
    --recon split,nearest,linear --keep-constant-leaves --no-planes --tolerances 1
fi
echo "accuracy_sweep.sh: measurements took $(( $(date +%s) - start )) s" >&2

if [[ $report == 1 ]]; then
  /usr/bin/python3 "$here/bench/accuracy_sweep.py" "$results" --doc "$here/docs/ACCURACY.md" \
    --figures "$here/docs/accuracy" --pngs "$out/png" \
    --command "bench/accuracy_sweep.sh --dims $dims --width $width --height $height --repeat $repeat"
fi
