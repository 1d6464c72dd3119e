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
    stability 45
    timeout 90 env OUT="$OUT/interop" FRAMES=10 bash "$ROOT/bench/gpu_interop.sh" >"$OUT/interop.log" 2>&1
    echo "interop: exit $? at ${SECONDS}s" >>"$OUT/interop.log"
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
    stability 45
    timeout 90 env OUT="$OUT/interop" FRAMES=10 bash "$ROOT/bench/gpu_interop.sh" >"$OUT/interop.log" 2>&1
    echo "interop: exit $? at ${SECONDS}s" >>"$OUT/interop.log"
    mkdir -p "$OUT/first"
    db=/tmp/svx-labels-2048.svxdb
    # svx-build is an MPI program even on one rank: Open MPI's runtime from the pack.
    [[ -f $db ]] || (source "$ROOT/device/mpi/env.sh" && timeout 200 "$ROOT/device/app/svx-build" \
      synth:preset=intersecting:dims=2048:kind=label --threads "$(nproc)" -o "$db") \
      >"$OUT/first/build.log" 2>&1
    echo "build: exit $? at ${SECONDS}s" >>"$OUT/first/build.log"
    sed -e "s|^database = .*|database = \"$db\"|" "$ROOT/configs/scenes/intersecting-labels.toml" \
      >"$OUT/first/labels.toml"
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
  *) echo "PART must be 1, 2, 3, short, check, render or upload" >&2; exit 2 ;;
esac
# At most 8 files come back from $OUT: everything but the images in one
# archive, the workstation summary beside it.
if [[ ${BUNDLE:-1} == 1 ]]; then
  tar -czf /tmp/results.tgz -C "$OUT" --exclude='*.png' . &&
    find "$OUT" -mindepth 1 -delete && mv /tmp/results.tgz "$OUT/" &&
    tar -xzf "$OUT/results.tgz" -C "$OUT" ./ws/summary.md 2>/dev/null
  ls -la "$OUT"
fi
