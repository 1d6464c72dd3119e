#!/usr/bin/env bash
# CPU vs CUDA rendering on one GPU machine, in one go (ARCHITECTURE §4, docs/RENDERING.md §Bench):
#  (a) a label volume (svx synth --preset intersecting, ≥ 2048³ by default) built as split voxels
#      and as a linear grid pyramid — or prebuilt databases given as arguments. The build uses
#      bench/svx_fixture_build (the same library path as a one-rank svx-build, without MPI: GPU
#      machines here have no MPI runtime); set BUILDER=.../svx-build where one exists;
#  (b) the same scenes rendered by --backend cpu and --backend cuda, float images compared:
#      max |Δ| and RMSE over all RGBA channels, and the fraction of pixels with a channel off by
#      more than 0.01; pass = RMSE ≤ 1e-3 and max |Δ| ≤ 0.1 (the DDA may order a tie between
#      two cell faces differently under FMA contraction: a zero-length segment, not a colour);
#  (c) 1920×1080 at pixel tolerance 1 and 4: first frame (from opening the database: includes
#      summary reads, brick loads and uploads) and steady state (median of the repeats, bricks
#      resident), split vs trilinear;
#  (d) $OUT/render_gpu_summary.json and .md, every stats JSON, the images; nsys / ncu reports
#      when those tools exist.
#
# Usage:  bench/render_gpu.sh [SPLIT_DB [LINEAR_DB]]
#   env:  OUT (default ./out/render-gpu), DIMS (2048), BUILD (build-render), REPEAT (5),
#         CACHE_MB (16384), WORK (scratch for generated volumes, default $OUT/work),
#         BUILDER (default $BUILD/bench/svx_fixture_build)
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$ROOT/out/render-gpu}
DIMS=${DIMS:-2048}
BUILD=${BUILD:-$ROOT/build-render}
REPEAT=${REPEAT:-5}
CACHE_MB=${CACHE_MB:-16384}
WORK=${WORK:-$OUT/work}
BUILDER=${BUILDER:-$BUILD/bench/svx_fixture_build}
mkdir -p "$OUT" "$WORK"
log() { echo "[render_gpu] $*" | tee -a "$OUT/log.txt"; }

if [[ ! -x $BUILD/app/svx-render ]]; then
  log "building svx, svx-build, svx-render in $BUILD"
  cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release >>"$OUT/log.txt" 2>&1
  ninja -C "$BUILD" svx svx_fixture_build svx-render >>"$OUT/log.txt" 2>&1
fi
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv >"$OUT/gpu.txt" 2>&1 || true

SPLIT_DB=${1:-}
LINEAR_DB=${2:-}
if [[ -z $SPLIT_DB ]]; then
  SPLIT_DB=$WORK/intersecting-$DIMS.svxdb
  if [[ ! -f $SPLIT_DB ]]; then
    log "generating ${DIMS}³ label volume"
    "$BUILD/app/svx" synth --preset intersecting --dims "$DIMS" --kind label \
      -o "$WORK/intersecting-$DIMS.nhdr" >>"$OUT/log.txt" 2>&1
    log "building split database (this is the long step on few cores)"
    "$BUILDER" "$WORK/intersecting-$DIMS.nhdr" --kind label -o "$SPLIT_DB" 2>&1 | tee -a "$OUT/log.txt"
  fi
  if [[ -z $LINEAR_DB ]]; then
    LINEAR_DB=$WORK/intersecting-$DIMS-linear.svxdb
    if [[ ! -f $LINEAR_DB ]]; then
      log "building linear grid pyramid"
      "$BUILDER" "$WORK/intersecting-$DIMS.nhdr" --kind label --reconstruction linear \
        -o "$LINEAR_DB" 2>&1 | tee -a "$OUT/log.txt" || { log "linear build failed"; LINEAR_DB=; }
    fi
  fi
fi

# The scene: the intersecting preset's labels, orbit camera, shading + specular.
SCENE=$OUT/scene.toml
sed -e "s|^database = .*|database = \"$SPLIT_DB\"|" \
    -e 's|^width = .*|width = 1920|' -e 's|^height = .*|height = 1080|' \
    "$ROOT/configs/scenes/intersecting-labels.toml" >"$SCENE"

run() {  # name db backend tolerance mode
  local name=$1 db=$2 backend=$3 tol=$4 mode=$5
  log "render $name"
  "$BUILD/app/svx-render" "$SCENE" --database "$db" --backend "$backend" --tolerance "$tol" \
    --reconstruction "$mode" --repeat "$REPEAT" --cache-mb "$CACHE_MB" \
    -o "$OUT/$name.png" --float "$WORK/$name.f32" --stats "$OUT/$name.json" >>"$OUT/log.txt" 2>&1 \
    || { log "  $name failed (exit $?)"; return 0; }
}

for tol in 1 4; do
  for backend in cpu cuda; do
    run "split-tol$tol-$backend" "$SPLIT_DB" $backend $tol split
    [[ -n $LINEAR_DB ]] && run "linear-tol$tol-$backend" "$LINEAR_DB" $backend $tol linear
  done
done

if command -v nsys >/dev/null; then
  log "nsys profile (tolerance 1, split)"
  nsys profile -o "$OUT/nsys-split" --force-overwrite true "$BUILD/app/svx-render" "$SCENE" \
    --backend cuda --repeat 3 -o "$OUT/nsys.png" >>"$OUT/log.txt" 2>&1 || true
fi
if command -v ncu >/dev/null; then
  log "ncu (one launch of trace_rays)"
  ncu --kernel-name regex:for_each_item --launch-count 1 --set full -o "$OUT/ncu-split" -f \
    "$BUILD/app/svx-render" "$SCENE" --backend cuda -o "$OUT/ncu.png" >>"$OUT/log.txt" 2>&1 || true
fi

python3 - "$OUT" "$WORK" <<'PY'
import json, math, os, struct, sys
out, work = sys.argv[1], sys.argv[2]
def load_img(p):
    h = json.load(open(p + ".json"))
    raw = open(p, "rb").read()
    return h["width"], h["height"], struct.unpack("<%df" % (len(raw) // 4), raw)
def stats(name):
    p = os.path.join(out, name + ".json")
    return json.load(open(p)) if os.path.exists(p) else None
rows, comps = [], []
for mode in ("split", "linear"):
    for tol in (1, 4):
        for be in ("cpu", "cuda"):
            s = stats(f"{mode}-tol{tol}-{be}")
            if not s: continue
            fr = s["frames"]
            steady = sorted(f["frame_ms"] for f in fr[1:]) or [fr[0]["frame_ms"]]
            kern = sorted(f["kernel_ms"] for f in fr[1:]) or [fr[0]["kernel_ms"]]
            rows.append(dict(mode=mode, tolerance=tol, backend=be, device=s["device"],
                             first_frame_ms=fr[0].get("since_open_ms", fr[0]["frame_ms"]),
                             steady_frame_ms=steady[len(steady) // 2], steady_kernel_ms=kern[len(kern) // 2],
                             bricks=fr[0]["cut"]["brick_leaves"], bytes_read=fr[0]["loader"]["bytes_read"],
                             dda_steps=fr[-1]["dda_steps"], budget_limited=fr[0]["cut"]["budget_limited"]))
        a, b = (os.path.join(work, f"{mode}-tol{tol}-{be}.f32") for be in ("cpu", "cuda"))
        if os.path.exists(a) and os.path.exists(b):
            w, h, x = load_img(a); _, _, y = load_img(b)
            d = [abs(p - q) for p, q in zip(x, y)]
            rmse = math.sqrt(sum(v * v for v in d) / len(d))
            bad = sum(1 for i in range(0, len(d), 4) if max(d[i:i + 4]) > 0.01) / (len(d) / 4)
            comps.append(dict(mode=mode, tolerance=tol, max_abs=max(d), rmse=rmse, pixels_over_0_01=bad,
                              passed=rmse <= 1e-3 and max(d) <= 0.1))
summary = dict(images=comps, timings=rows, metric="CPU vs CUDA over RGBA premultiplied float32: "
               "max |diff|, RMSE; pass = RMSE <= 1e-3 and max <= 0.1")
json.dump(summary, open(os.path.join(out, "render_gpu_summary.json"), "w"), indent=2)
with open(os.path.join(out, "render_gpu_summary.md"), "w") as f:
    f.write("# svx-render CPU vs CUDA\n\n| mode | tol | backend | device | first frame ms | steady ms | kernel ms | bricks | bytes read | DDA steps |\n|---|---|---|---|---|---|---|---|---|---|\n")
    for r in rows:
        f.write(f"| {r['mode']} | {r['tolerance']} | {r['backend']} | {r['device']} | {r['first_frame_ms']:.1f} | {r['steady_frame_ms']:.1f} | {r['steady_kernel_ms']:.1f} | {r['bricks']}{' (budget)' if r['budget_limited'] else ''} | {r['bytes_read']} | {r['dda_steps']} |\n")
    f.write("\n| mode | tol | max abs | RMSE | pixels > 0.01 | pass |\n|---|---|---|---|---|---|\n")
    for c in comps:
        f.write(f"| {c['mode']} | {c['tolerance']} | {c['max_abs']:.2e} | {c['rmse']:.2e} | {c['pixels_over_0_01']:.4f} | {c['passed']} |\n")
print(open(os.path.join(out, "render_gpu_summary.md")).read())
PY
