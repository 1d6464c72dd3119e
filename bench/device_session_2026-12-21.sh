#!/usr/bin/env bash
# One short device call (session of 2026-12-21, 240 s of device time left): the empty-space
# skipping of render/ray_caster.h on the GPU. First the CUDA instances of the stability suite
# (every CUDA frame compared with the CPU backend's) and svx_cuda_tests (bench/gpu_stability.sh,
# FILTER *Cuda*:Cuda*), then the bonsai databases of bench/vtk_peer.sh with svx-render
# --backend cuda at 1920×1080 and 3840×2160, split at tolerance 1 and trilinear on the full
# pyramid (median of the frames after the first). Pack here:
#   scripts/package-device.sh && mkdir -p device-pack &&
#   tar -cJf device-pack/gpu-check.tar.xz --exclude=device/glibc device \
#     out/vtk-peer/bonsai-split.svxdb out/vtk-peer/bonsai-linear.svxdb out/vtk-peer/scene.toml
# then run(command="tar -xJf device-pack/gpu-check.tar.xz && bash bench/device_session_2026-12-21.sh",
#          carry=["device-pack/gpu-check.tar.xz"])
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$ROOT/out/device-session}
mkdir -p "$OUT"
export LD_LIBRARY_PATH=$ROOT/device/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
FILTER='*Cuda*:Cuda*' TIMEOUT=${STABILITY_S:-90} OUT="$OUT/stability" \
  bash "$ROOT/bench/gpu_stability.sh" >"$OUT/stability.log" 2>&1
echo "stability: exit $? at ${SECONDS}s" >>"$OUT/stability.log"
cd "$ROOT/out/vtk-peer" || exit 2
for size in 1920x1080 3840x2160; do
  w=${size%x*} h=${size#*x}
  timeout 40 "$ROOT/device/app/svx-render" scene.toml --backend cuda --database bonsai-split.svxdb \
    --width "$w" --height "$h" \
    --effects shading --tolerance 1 --repeat 11 -o "$OUT/split-$size.png" \
    --stats "$OUT/split-$size.json" >>"$OUT/render.log" 2>&1
  echo "split $size: exit $?" >>"$OUT/render.log"
  timeout 40 "$ROOT/device/app/svx-render" scene.toml --backend cuda --database bonsai-linear.svxdb \
    --reconstruction linear --width "$w" --height "$h" --effects shading --tolerance 0.5 \
    --repeat 11 -o "$OUT/trilinear-$size.png" --stats "$OUT/trilinear-$size.json" >>"$OUT/render.log" 2>&1
  echo "trilinear $size: exit $?" >>"$OUT/render.log"
done
echo "done at ${SECONDS}s" >>"$OUT/render.log"
