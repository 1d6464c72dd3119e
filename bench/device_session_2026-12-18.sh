#!/usr/bin/env bash
# One device call (session of 2026-12-18): the rank scaling of issue 13 on the host's 16 cores
# (bench/rank_scaling_session.sh, capped at RS_S seconds), then on the GPU the 2048³ label
# volume and Nsight Compute on its steady split frame at 1080p and 4K (bench/gpu_workstation.sh
# SECTIONS="machine build ncu"). Pack here with scripts/package-device.sh --workstation, then
#   run(command="tar -xJf device-pack/workstation.tar.xz && bash bench/device_session_2026-12-18.sh",
#       carry=["device-pack/workstation.tar.xz"])
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$ROOT/out/device-session}
RS_S=${RS_S:-270}
mkdir -p "$OUT"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader >"$OUT/gpu.txt" 2>&1
timeout "$RS_S" env OUT="$OUT/rank-scaling" bash "$ROOT/bench/rank_scaling_session.sh" >"$OUT/rank-scaling.log" 2>&1
echo "rank scaling: exit $?" >>"$OUT/rank-scaling.log"
BUILD_VOLUMES=labels SECTIONS="machine build ncu" BUDGET_S=$((570 - SECONDS)) OUT="$OUT/gpu" \
  bash "$ROOT/bench/gpu_workstation.sh" >"$OUT/gpu.log" 2>&1
echo "gpu: exit $? at ${SECONDS}s" >>"$OUT/gpu.log"
