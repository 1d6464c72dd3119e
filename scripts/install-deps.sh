#!/usr/bin/env bash
# Installs every package svx builds, tests and benchmarks with, from Debian 12's archive.
# Run as root (or with sudo). CUDA is optional: nvcc in /usr/local/cuda enables device code.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git python3
  libopenmpi-dev openmpi-bin            # MPI (distributed build)
  libhdf5-dev                           # HDF5 input
  liblzo2-dev                           # brick compression
  libdb++-dev                           # Berkeley DB C++ API (the octree database)
  libtbb-dev                            # oneTBB (threads in the build and the CPU renderer)
  zlib1g-dev libpng-dev                 # gzip/zlib inputs, PNG output
  libfmt-dev libspdlog-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libglfw3-dev libimgui-dev libstb-dev libgl-dev  # the viewer svx-view (window, UI, OpenGL)
  libgl1-mesa-dri libglx-mesa0 xvfb xauth xdotool  # its tests: software OpenGL in a virtual X server, real input events
  libegl-dev                            # EGL headers: the headless CUDA-OpenGL interop test
  clang libclang-rt-14-dev              # libFuzzer + ASan/UBSan: the fuzz and sanitizer build (scripts/fuzz.sh)
)

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: every package is installed"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
