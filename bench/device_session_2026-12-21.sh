#!/usr/bin/env bash
# The device session of 2026-12-21 (1 800 s of device time, ~1 300 s left after refusals): two
# back-to-back calls to one warm machine, PART=1 and 2 (each ≤ 600 s; the work directory
# /tmp/svx-ws survives between calls on the warm machine, so part 2 reuses part 1's databases),
# and PART=3 if time is left.
#   part 1  the card; the CUDA instances of the stability suite and svx_cuda_tests (every CUDA
#           frame compared with the CPU backend's: the empty-space skipping of
#           render/ray_caster.h on the GPU); the bonsai databases of bench/vtk_peer.sh with
#           svx-render --backend cuda at 1080p and 4K (split tolerance 1, trilinear on the full
#           pyramid); then bench/gpu_workstation.sh SECTIONS="machine build" on the 2048³ labels
#           (split and linear; BUILD_VOLUMES, default "labels"), then the rank scaling of issue 13
#           on the host's 16 cores (bench/rank_scaling_session.sh) in what is left of 585 s
#           (RS=0: not, when the device time left must go to part 2)
#   part 2  bench/gpu_workstation.sh SECTIONS="render viewer large ncu tests" and its summary
#   part 3  the rank scaling again, whole (RS_S, 560 s)
#   render  the stability cases, the interop test, bonsai, and the labels and CT built and
#           rendered (svx-render rows only), in one call
#   upload  the stability cases, the interop test, the labels' first and steady frames, then the
#           rank scaling, in one call
#   gpu     the stability cases and the interop test, the 2048³ labels built, then svx-render's
#           first and steady frames with the parallel uploads (device/app/svx-render: must exit
#           0) against the synchronous ones (svx-render-sync) and the register-capped kernels
#           (svx-render-b4, -b6: SVX_CUDA_MIN_BLOCKS), an ncu occupancy line for each, then the
#           rank scaling after the levels lost their barriers (1 and 16 ranks), in one call
#   rows    the host's own throughput limit (a 1-rank intensity build alone, then 16 at once),
#           then issue 16's svx-render rows (bench/gpu_workstation.sh SECTIONS="machine build
#           render": the 2048³ labels and CT, split against trilinear, 1080p and 4K, tolerance 1
#           and 2) with the register cap now the default (6 blocks), then the labels' 4K and
#           1080p frames with no cap (svx-render-b0) and 8 blocks (svx-render-b8) beside it
#   final   the host's ceiling and the rank scaling (1 and 16 ranks) on one host, then the
#           headless viewer's orbit on the 2048³ labels, in one call
#   loaders issue 16's first frame against the brick loader's thread count: the 2048³ labels
#           built, then svx-render's first 1080p tolerance-1 frame with --loader-threads 4 (the
#           automatic count on 16 cores before 2026-12-22), 8, 12, 16 and 2, alternated, three
#           rounds, then the same at 4K (2026-12-22); LOADERS and SIZES choose other counts (0:
#           the automatic one) and sizes
#   viewer  issue 16's viewer section alone (bench/gpu_workstation.sh SECTIONS="machine build
#           viewer" on the 2048³ labels; VIEWER_S, default 380, bounds it) (2026-12-22)
#   fuzz    issue 14 on the host's CPUs: fuzz_tiff and fuzz_inflate (the ASan + UBSan fuzz build,
#           packed by scripts/package-device.sh --fuzz into device-pack/fuzz.tar.xz), each one
#           libFuzzer run in fork mode over every core for FUZZ_S seconds (default 270), from a
#           random seed; a failure's reproducers and log come back under fuzz-TARGET/
#   large   issue 16's larger-than-the-cache section alone (bench/gpu_workstation.sh
#           SECTIONS="machine build large": svx-render --progressive over the 120-frame path
#           and the viewer's orbit with a quarter of the cut's cache), then issue 17's
#           svx_reader_bench on the host's cores (READER_REPEAT, default 20) (2026-12-22)
#   verify  after the upload budget and the tree-walked cut (2026-12-22): the 2048³ labels built,
#           issue 16's svx-render rows (split against trilinear, 1080p and 4K, tolerance 1 and
#           2) and the larger-than-the-cache section (bench/gpu_workstation.sh SECTIONS="machine
#           build render large"), then the headless viewer's orbit (SECTIONS="machine viewer")
#   first   issue 16's first frame from opening after the backend was made in the background
#           (2026-12-22, fourth session): the 2048³ labels built, then svx-render (the new one)
#           against svx-render-before (the commit before, out/cuda-variants/), alternated, four
#           rounds of 1080p and 4K at tolerance 1, each run's since_open_ms and open_ms in
#           first-frame/summary.txt; then the svx-render rows, the larger-than-the-cache section
#           and the headless viewer's orbit as PART=verify does, within the call's budget
#   viewer-ab  the headless viewer's orbits (bench/gpu_workstation.sh SECTIONS="machine viewer"),
#           this build's binaries (device/app) against an earlier commit's (device/app-before,
#           out/cuda-variants/app-before when packed), alternated, two rounds, on the 2048³ labels
#           (split only); then the larger-than-the-cache section with this build's (2026-12-22)
#   scale   issue 13 on the host's CPUs only: the rank scaling whole (1-rank baselines beside 16
#           ranks on one host), then the tiled preset's labels at 1024³, 2048³ and 4096³
#           (bench/scale_run.sh: time per voxel at constant content per voxel), in one call
# What comes back is one archive, $OUT/results.tgz (a call returns at most 8 files), and the
# workstation summary ($OUT/ws/summary.md); BUNDLE=0 leaves $OUT as it is.
# Pack here:
#   scripts/package-device.sh --workstation     (device-pack/workstation.tar.xz)
#   bash bench/vtk_peer.sh                      (out/vtk-peer: the bonsai databases and scene)
# then, for P in 1 2 3:
#   run(command="tar -xJf device-pack/workstation.tar.xz && PART=P bash bench/device_session_2026-12-21.sh",
#       carry=["device-pack/workstation.tar.xz", "out/vtk-peer"])
# Everything goes to $OUT (the folder that comes back).
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$ROOT/out/device-session}
PART=${PART:-1}
mkdir -p "$OUT"
export LD_LIBRARY_PATH=$ROOT/device/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
ws() { bash "$ROOT/bench/gpu_workstation.sh"; }
# The bonsai databases of bench/vtk_peer.sh, CUDA, 1080p and 4K: split tolerance 1, trilinear.
bonsai() {
  mkdir -p "$OUT/bonsai"
  (
    cd "$ROOT/out/vtk-peer" || exit 2
    sed -i "s|^database = .*|database = \"$PWD/bonsai-split.svxdb\"|" scene.toml
    for size in 1920x1080 3840x2160; do
      w=${size%x*} h=${size#*x}
      timeout 40 "$ROOT/device/app/svx-render" scene.toml --backend cuda --database bonsai-split.svxdb \
        --width "$w" --height "$h" --effects shading --tolerance 1 --repeat 11 \
        -o "$OUT/bonsai/split-$size.png" --stats "$OUT/bonsai/split-$size.json"
      echo "split $size: exit $?"
      timeout 40 "$ROOT/device/app/svx-render" scene.toml --backend cuda --database bonsai-linear.svxdb \
        --reconstruction linear --width "$w" --height "$h" --effects shading --tolerance 0.5 \
        --repeat 11 -o "$OUT/bonsai/trilinear-$size.png" --stats "$OUT/bonsai/trilinear-$size.json"
      echo "trilinear $size: exit $?"
    done
  ) >"$OUT/bonsai/log.txt" 2>&1
  echo "bonsai done at ${SECONDS}s" >>"$OUT/bonsai/log.txt"
}
# The card, then the CUDA instances of the stability suite and svx_cuda_tests, capped at $1 s.
stability() {
  nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader >"$OUT/gpu.txt" 2>&1
  FILTER='*Cuda*:Cuda*' TIMEOUT=$1 OUT="$OUT/stability" \
    bash "$ROOT/bench/gpu_stability.sh" >"$OUT/stability.log" 2>&1
  echo "stability: exit $? at ${SECONDS}s" >>"$OUT/stability.log"
}
# The rank scaling of issue 13 on the host's cores, capped at $1 s.
rank_scaling() {
  timeout "$1" env OUT="$OUT/rank-scaling" UNIFORM_RANKS="${UNIFORM_RANKS:-1 16}" \
    SKEWED_RANKS="${SKEWED_RANKS:-1 2 4 8 16}" bash "$ROOT/bench/rank_scaling_session.sh" \
    >"$OUT/rank-scaling.log" 2>&1
  echo "rank scaling: exit $? at ${SECONDS}s" >>"$OUT/rank-scaling.log"
}
# The CUDA stability cases (45 s) and the interop test.
stability_and_interop() {
  stability 45
  timeout 90 env OUT="$OUT/interop" FRAMES=10 bash "$ROOT/bench/gpu_interop.sh" >"$OUT/interop.log" 2>&1
  echo "interop: exit $? at ${SECONDS}s" >>"$OUT/interop.log"
}
# The 2048³ intersecting labels as split voxels from the procedural input (kept in /tmp across
# calls to a warm machine), and $OUT/first/labels.toml, the labels scene pointed at them.
labels_2048() {
  mkdir -p "$OUT/first"
  db=/tmp/svx-labels-2048.svxdb
  # svx-build is an MPI program even on one rank: Open MPI's runtime from the pack.
  [[ -f $db ]] || (source "$ROOT/device/mpi/env.sh" && timeout 200 "$ROOT/device/app/svx-build" \
    synth:preset=intersecting:dims=2048:kind=label --threads "$(nproc)" -o "$db") \
    >"$OUT/first/build.log" 2>&1
  echo "build: exit $? at ${SECONDS}s" >>"$OUT/first/build.log"
  sed -e "s|^database = .*|database = \"$db\"|" "$ROOT/configs/scenes/intersecting-labels.toml" \
    >"$OUT/first/labels.toml"
}
# The host's own ceiling for rank scaling: one 1-rank intensity build alone, then 16 at once
# (their slowdown is the cores' shared clock and memory, not svx's).
contention() {
  (
    source "$ROOT/device/mpi/env.sh"
    bash "$ROOT/bench/host_ceiling.sh" "$OUT/contention" "$ROOT/device/app"
  ) >"$OUT/contention.log" 2>&1
  echo "contention: exit $? at ${SECONDS}s" >>"$OUT/contention.log"
}
# Issue 16's svx-render rows and the larger-than-the-cache section (the call's budget up to $1 s),
# then the headless viewer's orbit (up to $2 s), on the 2048³ labels.
verify_rows() {
  BUILD_VOLUMES=labels SECTIONS="machine build render large" BUDGET_S=$(($1 - SECONDS)) \
    OUT="$OUT/ws" ws >"$OUT/ws.log" 2>&1
  echo "workstation: exit $? at ${SECONDS}s" >>"$OUT/ws.log"
  BUILD_VOLUMES=labels SECTIONS="machine viewer" BUDGET_S=$(($2 - SECONDS)) \
    OUT="$OUT/ws-viewer" ws >"$OUT/ws-viewer.log" 2>&1
  echo "viewer: exit $? at ${SECONDS}s" >>"$OUT/ws-viewer.log"
}
case $PART in
  1)
    stability "${STABILITY_S:-90}"
    bonsai
    BUILD_VOLUMES=${BUILD_VOLUMES:-labels} SECTIONS="machine build" BUDGET_S=$((400 - SECONDS)) \
      OUT="$OUT/ws" ws >"$OUT/ws-build.log" 2>&1
    echo "build: exit $? at ${SECONDS}s" >>"$OUT/ws-build.log"
    if [[ ${RS:-1} == 1 ]]; then
      rank_scaling $((585 - SECONDS))
    fi
    ;;
  2)
    SECTIONS="machine render viewer large ncu tests" BUDGET_S=${BUDGET_S:-580} OUT="$OUT/ws" ws \
      >"$OUT/ws-render.log" 2>&1
    echo "render: exit $? at ${SECONDS}s" >>"$OUT/ws-render.log"
    ;;
  3)
    rank_scaling "${RS_S:-560}"
    ;;
  short)
    # One call when less than one part's worth of device time is left: the CUDA stability
    # cases, the bonsai frames, the 2048³ labels built, rendered and orbited by the headless
    # viewer, and the packaged headless test, all inside 560 s (the workstation script caps
    # each step by what is left).
    stability 60
    bonsai
    BUILD_VOLUMES=labels SECTIONS="machine build render viewer tests" BUDGET_S=$((560 - SECONDS)) \
      OUT="$OUT/ws" ws >"$OUT/ws.log" 2>&1
    echo "workstation: exit $? at ${SECONDS}s" >>"$OUT/ws.log"
    ;;
  check)
    # Less still (under 300 s of device time): the CUDA stability cases and the bonsai frames —
    # the GPU's check of the empty-space skipping — and the packaged headless viewer test.
    stability 60
    bonsai
    SECTIONS="machine tests" BUDGET_S=120 OUT="$OUT/ws" ws >"$OUT/ws.log" 2>&1
    echo "workstation: exit $? at ${SECONDS}s" >>"$OUT/ws.log"
    ;;
  render)
    # Issue 16's svx-render rows again after the 8-bit frames (composited on the device, a
    # quarter of the float frame's bytes copied back) and the device-summed ray counters: the
    # CUDA stability cases, the interop test (its host-target case on the GPU), the bonsai
    # frames, then the 2048³ labels and 16-bit CT built and rendered, split vs trilinear.
    stability_and_interop
    bonsai
    BUILD_VOLUMES="labels ct" SECTIONS="machine build render" BUDGET_S=$((575 - SECONDS)) \
      OUT="$OUT/ws" ws >"$OUT/ws.log" 2>&1
    echo "workstation: exit $? at ${SECONDS}s" >>"$OUT/ws.log"
    ;;
  upload)
    # What is left of a session's device time (~450 s): the CUDA stability cases and the
    # interop test, the 2048³ labels built as split voxels from the procedural input, the first
    # and steady frames at 1080p tolerance 1 and 2 and 4K tolerance 1 (issue 16's first-frame
    # row), then the rank scaling (issue 13, the leaf level's tail claimed unit by unit) in what
    # is left of 575 s.
    stability_and_interop
    labels_2048
    for run in 1920x1080:1 1920x1080:2 3840x2160:1; do
      size=${run%:*} tol=${run#*:}
      timeout 40 "$ROOT/device/app/svx-render" "$OUT/first/labels.toml" --backend cuda \
        --width "${size%x*}" --height "${size#*x}" --tolerance "$tol" --repeat 11 --cache-mb 16384 \
        -o "/tmp/first-$size-$tol.png" --stats "$OUT/first/split-$size-tol$tol.json" \
        >>"$OUT/first/render.log" 2>&1
      echo "render $run: exit $? at ${SECONDS}s" >>"$OUT/first/render.log"
    done
    # The 1-rank baselines were measured by part 1 (unchanged by the tail's grain): 16 ranks of
    # the uniform volume, 2–16 of the skewed one.
    UNIFORM_RANKS=16 SKEWED_RANKS="2 4 8 16" rank_scaling $((575 - SECONDS))
    ;;
  gpu)
    stability_and_interop
    labels_2048
    # Alternated: each variant's first frame once per round, two rounds.
    for round in 1 2; do
      for variant in svx-render svx-render-sync svx-render-b4 svx-render-b6; do
        [[ -x $ROOT/device/app/$variant ]] || continue
        for run in 1920x1080:1 3840x2160:1; do
          size=${run%:*} tol=${run#*:}
          timeout 40 "$ROOT/device/app/$variant" "$OUT/first/labels.toml" --backend cuda \
            --width "${size%x*}" --height "${size#*x}" --tolerance "$tol" --repeat 11 --cache-mb 16384 \
            -o "/tmp/$variant-$size-$tol.png" --stats "$OUT/first/$variant-$size-tol$tol-r$round.json" \
            >>"$OUT/first/render.log" 2>&1
          echo "$variant $run round $round: exit $? at ${SECONDS}s" >>"$OUT/first/render.log"
        done
      done
    done
    for variant in svx-render svx-render-b4 svx-render-b6; do
      cmp "/tmp/svx-render-3840x2160-1.png" "/tmp/$variant-3840x2160-1.png" >/dev/null 2>&1
      echo "$variant 4K image equal to svx-render's: $([[ $? == 0 ]] && echo yes || echo no)" >>"$OUT/first/render.log"
    done
    if command -v ncu >/dev/null; then
      for variant in svx-render svx-render-b4 svx-render-b6; do
        timeout 60 ncu --kernel-name regex:for_each_item --launch-skip 5 --launch-count 1 \
          --metrics launch__registers_per_thread,launch__occupancy_limit_registers,sm__warps_active.avg.pct_of_peak_sustained_active,gpu__time_duration.sum,launch__grid_size \
          "$ROOT/device/app/$variant" "$OUT/first/labels.toml" --backend cuda --width 3840 --height 2160 \
          --tolerance 1 --repeat 8 --cache-mb 16384 -o /tmp/ncu.png >"$OUT/first/ncu-$variant.txt" 2>&1
        echo "ncu $variant: exit $? at ${SECONDS}s" >>"$OUT/first/render.log"
      done
    fi
    UNIFORM_RANKS="1 16" SKEWED_RANKS="1 16" rank_scaling $((580 - SECONDS))
    ;;
  rows)
    contention
    BUILD_VOLUMES="labels ct" SECTIONS="machine build render" BUDGET_S=$((500 - SECONDS)) \
      OUT="$OUT/ws" ws >"$OUT/ws.log" 2>&1
    echo "workstation: exit $? at ${SECONDS}s" >>"$OUT/ws.log"
    mkdir -p "$OUT/cap"
    sed -e "s|^database = .*|database = \"/tmp/svx-ws/labels-2048.svxdb\"|" \
      "$ROOT/configs/scenes/intersecting-labels.toml" >"$OUT/cap/labels.toml"
    for round in 1 2; do
      for variant in svx-render svx-render-b0 svx-render-b8; do
        for size in 1920x1080 3840x2160; do
          [[ -x $ROOT/device/app/$variant ]] && timeout 30 "$ROOT/device/app/$variant" "$OUT/cap/labels.toml" \
            --backend cuda --width "${size%x*}" --height "${size#*x}" --tolerance 1 --repeat 11 \
            --cache-mb 16384 -o "/tmp/cap-$variant-$size.png" --stats "$OUT/cap/$variant-$size-r$round.json" \
            >>"$OUT/cap/log.txt" 2>&1
          echo "$variant $size round $round: exit $? at ${SECONDS}s" >>"$OUT/cap/log.txt"
        done
      done
    done
    ;;
  viewer)
    # Issue 16's viewer targets alone: the 2048³ labels built, then bench/gpu_workstation.sh's
    # viewer section (scripted orbits at 1080p and 4K, the first settled frame, screenshots
    # against svx-render) with the automatic loader count of 2026-12-22.
    BUILD_VOLUMES=labels SECTIONS="machine build viewer" BUDGET_S=$((${VIEWER_S:-380} - SECONDS)) \
      OUT="$OUT/ws" ws >"$OUT/ws.log" 2>&1
    echo "workstation: exit $? at ${SECONDS}s" >>"$OUT/ws.log"
    ;;
  final)
    # The host's ceiling, the rank scaling at 1 and 16 ranks on the same host, then the headless
    # viewer's orbit on the 2048³ labels with the register cap and the parallel uploads.
    contention
    UNIFORM_RANKS="1 16" SKEWED_RANKS="1 16" rank_scaling 300
    BUILD_VOLUMES=labels SECTIONS="machine build viewer" BUDGET_S=$((560 - SECONDS)) \
      OUT="$OUT/ws" ws >"$OUT/ws.log" 2>&1
    echo "workstation: exit $? at ${SECONDS}s" >>"$OUT/ws.log"
    ;;
  loaders)
    labels_2048
    mkdir -p "$OUT/loaders"
    for size in ${SIZES:-1920x1080 3840x2160}; do
      rounds="1 2 3"; [[ $size == 3840x2160 ]] && rounds="1 2"
      for round in $rounds; do
        for lt in ${LOADERS:-4 8 12 16 2}; do
          timeout 40 "$ROOT/device/app/svx-render" "$OUT/first/labels.toml" --backend cuda \
            --width "${size%x*}" --height "${size#*x}" --tolerance 1 --repeat 3 --cache-mb 16384 \
            --loader-threads "$lt" -o "/tmp/loaders-$lt.png" \
            --stats "$OUT/loaders/$size-lt$lt-r$round.json" >>"$OUT/loaders/log.txt" 2>&1
          echo "$size loader threads $lt round $round: exit $? at ${SECONDS}s" >>"$OUT/loaders/log.txt"
        done
      done
    done
    ;;
  first)
    labels_2048
    mkdir -p "$OUT/first-frame"
    for round in 1 2 3 4; do
      for bin in svx-render svx-render-before; do
        for size in 1920x1080 3840x2160; do
          exe=$ROOT/device/app/$bin
          [[ $bin == svx-render-before ]] && exe=$ROOT/device/app-before/svx-render
          timeout 40 "$exe" "$OUT/first/labels.toml" --backend cuda \
            --width "${size%x*}" --height "${size#*x}" --tolerance 1 --repeat 3 --cache-mb 16384 \
            -o /tmp/first.png --stats "$OUT/first-frame/$bin-$size-r$round.json" \
            >>"$OUT/first-frame/log.txt" 2>&1
          echo "$bin $size round $round: exit $? at ${SECONDS}s" >>"$OUT/first-frame/log.txt"
        done
      done
    done
    python3 - "$OUT/first-frame" >"$OUT/first-frame/summary.txt" 2>&1 <<'PY'
import glob, json, os, statistics, sys
d = sys.argv[1]
rows = {}
for f in sorted(glob.glob(f"{d}/*.json")):
    name = os.path.basename(f)[:-5]
    binary, size, rnd = name.rsplit("-", 2)
    s = json.load(open(f))
    fr = s["frames"][0]
    o = s.get("open_ms", {})
    rows.setdefault((binary, size), []).append(fr["since_open_ms"])
    print(f"{name}: since_open {fr['since_open_ms']:.1f} ms, frame {fr['frame_ms']:.1f} "
          f"(upload {fr['upload_ms']:.1f}, wait {fr['wait_ms']:.1f}, cut {fr['cut_ms']:.1f}, "
          f"kernel {fr['kernel_ms']:.1f}), open_ms {json.dumps(o)}, steady "
          f"{statistics.median(x['frame_ms'] for x in s['frames'][1:]):.2f} ms, "
          f"{s['frames'][0]['cut']['brick_leaves']} bricks, device {s.get('device')}")
for (binary, size), v in sorted(rows.items()):
    print(f"{binary} {size}: first frame from opening median {statistics.median(v):.1f} ms, "
          f"min {min(v):.1f}, max {max(v):.1f} over {len(v)} runs")
PY
    verify_rows 470 585
    ;;
  viewer-ab)
    labels_2048
    mkdir -p /tmp/svx-ws && ln -sf /tmp/svx-labels-2048.svxdb /tmp/svx-ws/labels-2048.svxdb
    for round in 1 2; do
      for b in app app-before; do
        BIN=$ROOT/device/$b SECTIONS="machine viewer" BUDGET_S=110 OUT="$OUT/viewer-$b-r$round" \
          ws >"$OUT/viewer-$b-r$round.log" 2>&1
        echo "viewer $b round $round: exit $? at ${SECONDS}s" >>"$OUT/viewer-ab.log"
      done
    done
    SECTIONS="machine large" BUDGET_S=$((580 - SECONDS)) OUT="$OUT/ws" ws >"$OUT/ws.log" 2>&1
    echo "workstation: exit $? at ${SECONDS}s" >>"$OUT/ws.log"
    ;;
  large)
    BUILD_VOLUMES=labels SECTIONS="machine build large" BUDGET_S=$((${LARGE_S:-420} - SECONDS)) \
      OUT="$OUT/ws" ws >"$OUT/ws.log" 2>&1
    echo "workstation: exit $? at ${SECONDS}s" >>"$OUT/ws.log"
    mkdir -p "$OUT/readers"
    nproc >"$OUT/readers/cores.txt"
    timeout $((580 - SECONDS)) "$ROOT/device/bench/svx_reader_bench" /tmp/svx-rb \
      --repeat "${READER_REPEAT:-20}" >"$OUT/readers/bench.txt" 2>&1
    echo "reader bench: exit $? at ${SECONDS}s" >>"$OUT/readers/bench.txt"
    ;;
  verify)
    verify_rows 420 580
    ;;
  fuzz)
    for t in ${FUZZ_TARGETS:-tiff inflate}; do
      LD_LIBRARY_PATH=$ROOT/device/fuzz/lib:$LD_LIBRARY_PATH SVX_FUZZ_SEED=0 \
        bash "$ROOT/fuzz/run_fuzzer.sh" "$ROOT/device/fuzz/fuzz_$t" "$ROOT/fuzz/corpus/$t" \
        "${FUZZ_S:-270}" -fork="$(nproc)" -timeout=60 >"$OUT/fuzz-$t.log" 2>&1
      echo "fuzz_$t: exit $? at ${SECONDS}s on $(nproc) cores" >>"$OUT/fuzz-$t.log"
      dir=$(grep -o 'reproducer and log in .*' "$OUT/fuzz-$t.log" | sed 's/.* in //')
      [[ -n $dir ]] && mkdir -p "$OUT/fuzz-$t" && cp -r "$dir"/crash-* "$dir"/timeout-* \
        "$dir"/oom-* "$dir"/log.txt "$OUT/fuzz-$t/" 2>/dev/null
    done
    ;;
  scale)
    rank_scaling "${RS_S:-330}"
    (source "$ROOT/device/mpi/env.sh" && PRESET=tiled BIN="$ROOT/device/app" OUT="$OUT/scale-tiled" \
      WORK=/tmp/svx-scale-work CALL_S=$((585 - SECONDS)) \
      bash "$ROOT/bench/scale_run.sh" "${TILED_SIZES:-1024 2048 4096}" label) >"$OUT/scale-tiled.log" 2>&1
    echo "tiled scale run: exit $? at ${SECONDS}s" >>"$OUT/scale-tiled.log"
    ;;
  *) echo "PART must be 1, 2, 3, short, check, render, upload, gpu, rows, final, loaders, viewer, first, viewer-ab, large, verify, fuzz or scale" >&2; exit 2 ;;
esac
# At most 8 files come back from $OUT: everything but the images in one
# archive, the workstation summary beside it.
if [[ ${BUNDLE:-1} == 1 ]]; then
  tar -czf /tmp/results.tgz -C "$OUT" --exclude='*.png' . &&
    find "$OUT" -mindepth 1 -delete && mv /tmp/results.tgz "$OUT/" &&
    tar -xzf "$OUT/results.tgz" -C "$OUT" ./ws/summary.md 2>/dev/null
  ls -la "$OUT"
fi
