#!/usr/bin/env bash
# The device calls of the fourth session of 2026-12-25, with today's code: issue 16's
# workstation rows again (the renderer changed since the last GPU run: the trilinear march's
# footprint shading, the split cells' plane decode), then issue 13's rows that need the 16-core
# host (the assembly on every thread of rank 0's node, commit notices at 16 ranks, intensities
# at 16 ranks against one). Each PART is one call of at most ~590 s; the machine must stay warm
# between calls for the later ones to reuse /tmp (databases, work directories).
#   PART=ws     bench/gpu_workstation.sh, sections machine build render viewer large tests
#               (the 2048³ labels and 16-bit CT phantom from the procedural input, split and
#               linear, then every render / viewer / larger-than-the-cache row)
#   PART=ws2    what PART=ws left undone (the same WORK: databases reused), then ncu
#   PART=scale  the host's ceiling (one 1-rank intensity build alone, then 16 at once), the
#               uniform and skewed intensities at 1 and 16 ranks (bench/rank_scaling.sh), then
#               bench/scale_run.sh on the tiled intensities at 1024³ and 2048³ (assembly MB/s
#               against dd conv=fsync); env UNIFORM_S (250), SKEWED_S (420), SCALE_S (585): the
#               seconds into the call by which each part must end, TILED_SIZES ("1024 2048")
# Pack here:  scripts/build.sh (CUDA for sm_90), scripts/package-device.sh --workstation
# Call:       run(command="tar -xJf device-pack/workstation.tar.xz && PART=P bash bench/device_session_2026-12-25.sh",
#                 carry=["device-pack/workstation.tar.xz"])
# What comes back is $OUT/results.tgz (a call returns at most 8 files: everything but the
# images) and the summaries beside it.
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$ROOT/out/device-session}
PART=${PART:-ws}
mkdir -p "$OUT"
export LD_LIBRARY_PATH=$ROOT/device/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
ws() {
  OUT="$OUT/ws" WORK=/tmp/svx-ws bash "$ROOT/bench/gpu_workstation.sh" >>"$OUT/ws.log" 2>&1
  echo "workstation ($SECTIONS): exit $? at ${SECONDS}s" >>"$OUT/ws.log"
}
case $PART in
  ws)
    SECTIONS="machine build render viewer large tests" BUDGET_S=$((585 - SECONDS)) ws
    ;;
  ws2)
    SECTIONS=${WS2_SECTIONS:-machine viewer large tests ncu} BUDGET_S=$((585 - SECONDS)) ws
    ;;
  scale)
    (
      source "$ROOT/device/mpi/env.sh"
      nproc
      # The host's ceiling for 16 ranks × 1 thread: the same unit work 16 times at once.
      bash "$ROOT/bench/host_ceiling.sh" "$OUT/contention" "$ROOT/device/app"
      echo "contention done at ${SECONDS}s"
      export BIN=$ROOT/device/app INPUT=synth LABEL_DIMS=1024 INTENSITY_DIMS=640
      timeout $((${UNIFORM_S:-250} - SECONDS)) env RANKS="1 16" SCENE=intersecting OUT="$OUT/rs-uniform" \
        WORK=/tmp/svx-rs-uniform bash "$ROOT/bench/rank_scaling.sh"
      echo "uniform rank scaling: exit $? at ${SECONDS}s"
      timeout $((${SKEWED_S:-420} - SECONDS)) env RANKS="1 16" SCENE=skewed OUT="$OUT/rs-skewed" \
        WORK=/tmp/svx-rs-skewed bash "$ROOT/bench/rank_scaling.sh"
      echo "skewed rank scaling: exit $? at ${SECONDS}s"
      PRESET=tiled BIN="$ROOT/device/app" OUT="$OUT/scale-tiled" WORK=/tmp/svx-scale-work \
        CALL_S=$((${SCALE_S:-585} - SECONDS)) bash "$ROOT/bench/scale_run.sh" "${TILED_SIZES:-1024 2048}" intensity
      echo "tiled scale run: exit $? at ${SECONDS}s"
    ) >"$OUT/scale.log" 2>&1
    ;;
  *) echo "PART must be ws, ws2 or scale" >&2; exit 2 ;;
esac
tar -czf /tmp/results.tgz -C "$OUT" --exclude='*.png' . &&
  find "$OUT" -mindepth 1 -delete && mv /tmp/results.tgz "$OUT/" &&
  tar -xzf "$OUT/results.tgz" -C "$OUT" ./ws/summary.md 2>/dev/null
ls -la "$OUT"
