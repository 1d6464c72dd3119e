#!/usr/bin/env bash
# Packs what bench/gpu_session.sh needs on a GPU machine without Debian packages into ./device
# (git-ignored, carried by the device tool): svx, svx-render, svx_fixture_build and the CUDA
# test from ./build (configure with CUDA for sm_90), plus every shared library ldd lists except
# the C library's, which the machine provides (copies of those go to device/glibc for a machine
# whose C library is older).
set -euo pipefail
cd "$(dirname "$0")/.."
rm -rf device && mkdir -p device/app device/bench device/tests device/lib device/glibc
cp build/app/svx build/app/svx-render device/app/
cp build/bench/svx_fixture_build device/bench/
cp build/tests/cuda/svx_cuda_tests device/tests/
cp build/tests/cuda/svx_interop_tests device/tests/  # bench/gpu_interop.sh
cp build/tests/svx_stability_tests device/tests/  # bench/gpu_stability.sh (with svx_cuda_tests)
for b in device/app/* device/bench/* device/tests/*; do ldd "$b" | awk '/=>/ {print $3}'; done | sort -u |
  grep -vE '/(libc|libm|libpthread|libdl|librt)\.so' | xargs -I{} cp -L {} device/lib/
# svx_interop_tests loads libEGL.so.1 with dlopen (ldd does not list it): glvnd's dispatcher, so
# the GPU machine needs only the driver's EGL vendor library (libEGL_nvidia.so.0).
cp -L /lib/x86_64-linux-gnu/libEGL.so.1 /lib/x86_64-linux-gnu/libGLdispatch.so.0 device/lib/
cp -L /lib/x86_64-linux-gnu/libc.so.6 /lib/x86_64-linux-gnu/libm.so.6 /lib64/ld-linux-x86-64.so.2 device/glibc/
du -sh device
