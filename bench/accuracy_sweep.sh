#!/usr/bin/env bash
# The accuracy sweep (docs/ACCURACY.md, ARCHITECTURE §5): every accuracy knob — N, M, separation
# threshold, Lloyd cap vs exact 2-means, octree level / pixel tolerance, reconstruction
# (split / nearest / trilinear), effects — each with build time, database bytes, frame time and
# error against the exact analytic render; then the paper's claims on the real volumes of data/.
# Writes out/accuracy/results.jsonl and regenerates docs/ACCURACY.md (between its GENERATED
# markers) and docs/accuracy/*.png with bench/accuracy_sweep.py.
#
#   bench/accuracy_sweep.sh [--build DIR] [--dims 128] [--width 320] [--height 240]
#                           [--repeat 3] [--no-real] [--real-only] [--no-ct] [--ct-only]
#                           [--out DIR] [--no-report]
#
# --ct-only: only the CT-like section (configs/synth/ct-soft*.toml, bonsai): the old (threshold,
# the paper's) and the new (error-fitted) intensity construction side by side, appended to an
# existing results file.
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
ct=1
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
    --no-ct) ct=0; shift ;;
    --ct-only) scenes=0; real=0; ct=1; shift ;;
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
if [[ $scenes == 0 && $real == 0 && -f "$results" ]]; then  # --ct-only: replace the CT rows
  python3 -c 'import json,sys; p=sys.argv[1]; rows=[l for l in open(p) if l.strip() and not json.loads(l)["tag"].startswith("ct")]; open(p,"w").writelines(rows)' "$results"
fi
start=$(date +%s)
# S = 8: the brick size docs/ACCURACY.md's tables were measured with (svx-accuracy now defaults
# to svx-build's S = 32, like every other knob).
common=(--width "$width" --height "$height" --work "$work" --out "$results" --brick-size 8)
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
    run "${s[@]}" --tag M0 --recon split -M 0 --inner-overlap 0 --png-dir "$out/png"
    run "${s[@]}" --tag M1 --recon split -M 1
    # The inner levels' M (default 0 for labels, 2 for intensities): the paper's M = 2 at every
    # level, 1, and 0 (with side medians, the intensities' default before 2026-12-22).
    run "${s[@]}" --tag inner2 --recon split --inner-overlap 2 --png-dir "$out/png"
    run "${s[@]}" --tag inner1 --recon split --inner-overlap 1
    run "${s[@]}" --tag inner0 --recon split --inner-overlap 0 --inner-values median
    if [[ $scene == intensity ]]; then
      # Separation threshold (paper: 10 on 8-bit data) and the 2-means solver.
      for t in 2 5 20 40 80; do run "${s[@]}" --tag "threshold$t" --recon split --threshold "$t"; done
      # The paper's construction (split wherever 2-means separates; dominant inner values).
      run "${s[@]}" --tag old --recon split --construction threshold --inner-resample dominant \
        --inner-overlap 0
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
  # M = 0 everywhere, M = 2 at every level (the paper's) and inner M = 0 (the labels' default), on
  # the real volumes.
  for variant in "real-M0 -M 0 --inner-overlap 0" "real-inner2 --inner-overlap 2" \
    "real-inner0 --inner-overlap 0 --inner-values median"; do
    read -r tag flags <<<"$variant"
    read -r -a flags <<<"$flags"
    m=("${common[@]}" --repeat 1 --recon split "${flags[@]}" --tag "$tag")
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
if [[ $ct == 1 ]]; then
  # CT-like data (issue 15): soft gradients, blur, noise, thin features, anisotropic voxels.
  svx="$build/app/svx"
  [[ -x "$svx" ]] || { echo "accuracy_sweep.sh: $svx not built (ninja -C $build svx)" >&2; exit 2; }
  inputs=()
  for scene in ct-soft ct-soft-iso; do
    vol="$work/synth/$scene.nhdr"
    if [[ ! -f "$vol" || "$here/configs/synth/$scene.toml" -nt "$vol" ]]; then
      mkdir -p "$work/synth"
      "$svx" synth "$here/configs/synth/$scene.toml" -o "$vol" >&2
    fi
    inputs+=("$vol")
  done
  inputs+=("$here/data/bonsai.nii.gz")
  c=("${common[@]}" --repeat 1 --kind intensity --no-planes)
  for vol in "${inputs[@]}"; do
    # New (default): error-fitted split voxels, mean inner resampling; the baselines.
    run volume "$vol" "${c[@]}" --recon split,nearest,linear --tag ct --png-dir "$out/png"
    # Old: the paper's threshold rule with dominant inner values (format 1.1's construction).
    run volume "$vol" "${c[@]}" --recon split --construction threshold --inner-resample dominant \
      --inner-overlap 0 --tag ct-old --png-dir "$out/png"
    # Ablations: which half of the change does what.
    run volume "$vol" "${c[@]}" --recon split --inner-resample dominant --tag ct-error-dominant
    run volume "$vol" "${c[@]}" --recon split --inner-construction threshold --tag ct-inner-threshold
    run volume "$vol" "${c[@]}" --recon split --inner-values median --tag ct-inner-median
    run volume "$vol" "${c[@]}" --recon split --inner-overlap 0 --inner-values median --tag ct-inner0
  done
  vol="${inputs[0]}"  # knobs of the new construction, on the anisotropic phantom
  for mg in 0 0.3; do run volume "$vol" "${c[@]}" --recon split --margin "$mg" --tag "ct-margin$mg"; done
  run volume "$vol" "${c[@]}" --recon split --no-partial-volume --tag ct-midgap
  run volume "$vol" "${c[@]}" --recon split -M 0 --tag ct-M0
  run volume "$vol" "${c[@]}" --recon split -M 0 --construction threshold --inner-resample dominant \
    --inner-overlap 0 --tag ct-old-M0
fi
echo "accuracy_sweep.sh: measurements took $(( $(date +%s) - start )) s" >&2

if [[ $report == 1 ]]; then
  /usr/bin/python3 "$here/bench/accuracy_sweep.py" "$results" --doc "$here/docs/ACCURACY.md" \
    --figures "$here/docs/accuracy" --pngs "$out/png" \
    --command "bench/accuracy_sweep.sh --dims $dims --width $width --height $height --repeat $repeat"
fi
