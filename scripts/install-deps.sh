#!/usr/bin/env bash
# Installs every package svx builds, tests and benchmarks with, from Debian 12's archive.
# Run as root (or with sudo). CUDA is optional: nvcc in /usr/local/cuda enables device code.
# `install-deps.sh --bench` adds the peers the benchmarks compare against (VTK).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config python3
  git                                   # scripts/check-format.sh lists the tracked sources (ctest -L style)
  libopenmpi-dev openmpi-bin            # MPI (distributed build)
  slurmctld slurmd slurm-client munge   # the tests' one-node Slurm cluster (slurm/*.sbatch)
  libhdf5-dev                           # HDF5 input
  libtiff-dev                           # TIFF stack input
  libdeflate-dev                        # libtiff's Deflate codec, timed alone by bench/reader_bench
  libblosc-dev                          # Zarr input: Blosc-compressed chunks
  libgdcm-dev                           # DICOM series input
  liblzo2-dev                           # brick compression
  libdb++-dev                           # Berkeley DB C++ API (the octree database)
  libtbb-dev                            # oneTBB (threads in the build and the CPU renderer)
  zlib1g-dev libpng-dev                 # gzip/zlib inputs and the CRC-32 of records, PNG output
  libfmt-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  libgtest-dev libbenchmark-dev
  libglfw3-dev libimgui-dev libstb-dev libgl-dev  # the viewer svx-view (window, UI, OpenGL)
  libgl1-mesa-dri libglx-mesa0 xvfb xauth xdotool  # its tests: software OpenGL in a virtual X server, real input events
  libegl-dev libegl-mesa0               # EGL headers, Mesa's EGL: svx-view --headless and its test, the interop test
  pybind11-dev python3-dev python3-numpy  # the Python module svx (python/)
  python3-pytest python3-tifffile python3-zarr python3-matplotlib  # its tests and docs/python_example.py
  python3-pip python3-setuptools python3-wheel python3-venv  # `pip install .` (pyproject.toml)
  clang libclang-rt-14-dev              # libFuzzer + ASan/UBSan: the fuzz and sanitizer build (scripts/fuzz.sh)
  clang-format-14                       # the formatting check (scripts/check-format.sh, ctest -L style)
)

# --bench: also what bench/ scripts compare against (not needed to build or test):
# VTK 9's CPU ray caster and NIfTI reading for bench/vtk_peer.sh.
if [ "${1:-}" = "--bench" ]; then
  packages+=(python3-vtk9 python3-nibabel)
fi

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
