#!/usr/bin/env bash
# Packs what bench/gpu_session.sh needs on a GPU machine without Debian packages into ./device
# (git-ignored, carried by the device tool): svx, svx-render, svx-view, svx_fixture_build and the
# CUDA, interop and headless-viewer tests from ./build (configure with CUDA for sm_90), plus every
# shared library ldd lists except
# the C library's, which the machine provides (copies of those go to device/glibc for a machine
# whose C library is older).
#
#   scripts/package-device.sh           the GPU runs' binaries (bench/gpu_*.sh)
#   scripts/package-device.sh --x       also the window test and a virtual X server (Xvfb, XKB
#                                       data, Mesa's swrast for its GLX) and Mesa's GLX vendor
#                                       library for the window's client side, for
#                                       bench/gpu_viewer.sh; implies --mpi (the test builds with
#                                       svx-build). Too large to carry as it is: packed into
#                                       device-pack/ (bench/gpu_viewer.sh says how to send it)
#   scripts/package-device.sh --workstation   --mpi, then all of device/ (but device/glibc)
#                                       compressed into device-pack/workstation.tar.xz (device/
#                                       itself is over the 64 MiB a call carries), for
#                                       bench/gpu_workstation.sh (its header says how to run it)
#   scripts/package-device.sh --mpi     also svx-build and Open MPI's runtime, for
#                                       bench/gpu_workstation.sh and bench/rank_scaling.sh on a
#                                       machine without it: device/mpi/root.tar.xz holds mpirun,
#                                       orted, their plugins, help texts and configuration;
#                                       device/mpi/env.sh unpacks it beside itself and points
#                                       Open MPI and PMIx there
#   scripts/package-device.sh --fuzz    only fuzz_tiff and fuzz_inflate of ./build-fuzz
#                                       (scripts/fuzz.sh) and the libraries they load, into
#                                       device-pack/fuzz.tar.xz (device/fuzz), for
#                                       bench/device_session_2026-12-21.sh PART=fuzz; device/
#                                       is left as it is
set -euo pipefail
cd "$(dirname "$0")/.."
# Every shared library FILES… load but the C library's, copied into DIR.
copy_libs_to() {
  local dir=$1
  shift
  for f in "$@"; do ldd "$f"; done | awk '/=>/ && $3 ~ /^\// {print $3}' | sort -u |
    grep -vE '/(libc|libm|libpthread|libdl|librt)\.so' | xargs -r cp -L -t "$dir"/
}
copy_libs() { copy_libs_to device/lib "$@"; }
if [[ ${1:-} == --fuzz ]]; then
  rm -rf device/fuzz && mkdir -p device/fuzz/lib device-pack
  cp build-fuzz/fuzz/fuzz_tiff build-fuzz/fuzz/fuzz_inflate device/fuzz/
  copy_libs_to device/fuzz/lib device/fuzz/fuzz_*
  tar -cf - device/fuzz | xz -T0 -6 >device-pack/fuzz.tar.xz
  du -sh device-pack/fuzz.tar.xz
  exit 0
fi
rm -rf device && mkdir -p device/app device/bench device/tests device/lib device/glibc
cp build/app/svx build/app/svx-render build/app/svx-view device/app/
# Variants of svx-render built for an experiment (e.g. out/cuda-variants/svx-render-b4, built
# with -DSVX_CUDA_MIN_BLOCKS=4), carried beside it when present.
for v in out/cuda-variants/svx-render-*; do [[ -f $v ]] && cp "$v" device/app/; done
# Whole sets of another build's binaries (e.g. out/cuda-variants/app-before/{svx-render,svx-view}
# of an earlier commit) as device/app-before, for bench/gpu_workstation.sh BIN=… side by side.
for d in out/cuda-variants/app-*/; do [[ -d $d ]] && cp -r "$d" device/; done
cp build/bench/svx_fixture_build device/bench/
cp build/bench/svx_reader_bench device/bench/  # bench/device_session_2026-12-21.sh PART=large
cp build/tests/cuda/svx_cuda_tests device/tests/
cp build/tests/cuda/svx_interop_tests device/tests/  # bench/gpu_interop.sh
cp build/tests/svx_stability_tests device/tests/  # bench/gpu_stability.sh (with svx_cuda_tests)
cp build/tests/viewer/svx_viewer_headless_tests device/tests/  # bench/gpu_workstation.sh
# Copies into device/lib every library the given binaries load, but the C library's.
# svx_interop_tests loads libEGL.so.1 with dlopen (ldd does not list it): glvnd's dispatcher, so
# the GPU machine needs only the driver's EGL vendor library (libEGL_nvidia.so.0).
cp -L /lib/x86_64-linux-gnu/libEGL.so.1 /lib/x86_64-linux-gnu/libGLdispatch.so.0 device/lib/
# Dear ImGui's OpenGL 3 backend (Debian's 1.86) finds GL functions itself: it dlopens libGL.so.1
# and asks glXGetProcAddressARB, whatever the context's platform. glvnd's libGL answers from the
# dispatch table it shares with libEGL, so the headless viewer's UI works on an EGL context; the
# GPU machines have no libGL.so.1 of their own (without it: "Failed to initialize OpenGL loader!").
cp -L /lib/x86_64-linux-gnu/libGL.so.1 /lib/x86_64-linux-gnu/libGLX.so.0 device/lib/
cp -L /lib/x86_64-linux-gnu/libc.so.6 /lib/x86_64-linux-gnu/libm.so.6 /lib64/ld-linux-x86-64.so.2 device/glibc/
mpi=0 x=0 ws=0
case ${1:-} in
  --mpi) mpi=1 ;;
  --x) mpi=1 x=1 ;;
  --workstation) mpi=1 ws=1 ;;
esac
[[ $mpi == 1 ]] && cp build/app/svx-build device/app/
[[ $x == 1 ]] && cp build/tests/viewer/svx_viewer_window_tests device/tests/
copy_libs device/app/* device/bench/* device/tests/*
if [[ $mpi == 1 ]]; then
  mkdir -p device/mpi
  ompi=usr/lib/x86_64-linux-gnu/openmpi/lib pmix=usr/lib/x86_64-linux-gnu/pmix2
  tar -cJf device/mpi/root.tar.xz --exclude='*.la' --exclude='*.a' -C / usr/bin/orted \
    usr/bin/orterun usr/bin/mpirun.openmpi usr/share/openmpi etc/openmpi "$ompi/openmpi3" \
    "$pmix/lib/pmix" "$pmix/share"
  # The libraries the launcher and every plugin load (the plugins are dlopened: ldd each).
  copy_libs /usr/bin/orted /usr/bin/orterun /"$ompi"/openmpi3/*.so /"$pmix"/lib/pmix/*.so
  cat >device/mpi/env.sh <<'ENV'
# source device/mpi/env.sh (from the repository root on the lent machine). Unpacks into
# device/mpi/root, never into /: that machine may have its own, different PMIx or Open MPI
# plugins at Debian's paths. Points Open MPI and PMIx at these plugins instead.
root=$PWD/device/mpi/root
mkdir -p "$root" && tar -xJf device/mpi/root.tar.xz -C "$root"
ln -sf mpirun.openmpi "$root/usr/bin/mpirun"
export PATH=$root/usr/bin:$PATH
export LD_LIBRARY_PATH=$PWD/device/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
export OMPI_MCA_mca_base_component_path=$root/usr/lib/x86_64-linux-gnu/openmpi/lib/openmpi3
export PMIX_MCA_mca_base_component_path=$root/usr/lib/x86_64-linux-gnu/pmix2/lib/pmix
export OPAL_PKGDATADIR=$root/usr/share/openmpi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# One host, shared memory only; no ssh there (the agent is named only to pass its check).
export OMPI_MCA_btl=self,vader OMPI_MCA_pml=ob1 OMPI_MCA_mtl=^ofi OMPI_MCA_plm_rsh_agent=/bin/false
ENV
fi
if [[ $x == 1 ]]; then
  # Added on the lent machine only where absent (tar --skip-old-files): Xvfb looks for xkbcomp,
  # the XKB data and the DRI drivers at these compiled-in paths. Their libraries go to device/lib.
  mkdir -p device/x
  tar -cJf device/x/root.tar.xz -C / usr/bin/Xvfb usr/bin/xkbcomp usr/share/X11/xkb \
    usr/lib/x86_64-linux-gnu/dri/swrast_dri.so usr/lib/xorg/protocol.txt
  copy_libs /usr/bin/Xvfb /usr/bin/xkbcomp /usr/lib/x86_64-linux-gnu/dri/swrast_dri.so
  # xdotool drives the window test's mouse, wheel and keys (found on PATH: bench/gpu_viewer.sh).
  mkdir -p device/x/bin && cp /usr/bin/xdotool device/x/bin/ && copy_libs /usr/bin/xdotool
  # The window's client side is glvnd's (libGL, libGLX, in device/lib from svx-view's ldd). An
  # Xvfb has no NVIDIA GLX server side, so the vendor library must be Mesa's: libGLX_mesa.so.0
  # (glvnd dlopens it by name from LD_LIBRARY_PATH when __GLX_VENDOR_LIBRARY_NAME=mesa) and what
  # it loads; it renders with swrast_dri.so at the compiled-in path x/root.tar.xz restores.
  cp -L /lib/x86_64-linux-gnu/libGLX_mesa.so.0 device/lib/
  copy_libs /lib/x86_64-linux-gnu/libGLX_mesa.so.0
  rm -rf device-pack && mkdir -p device-pack
  # Two packs, each under the 64 MiB a call carries, sent in two calls to one warm machine:
  # Mesa's software renderer with LLVM (mesa.tar.xz), then the rest, without what
  # bench/gpu_viewer.sh does not run (device.tar.xz).
  mesa=(device/lib/libLLVM-15.so.1 device/lib/libicudata.so.72 device/lib/libz3.so.4)
  tar -cf - "${mesa[@]}" | xz -T0 -8 >device-pack/mesa.tar.xz
  tar -cf - --exclude=device/glibc --exclude=device/bench --exclude=device/tests/svx_stability_tests \
    --exclude=device/tests/svx_cuda_tests --exclude=device/tests/svx_interop_tests \
    "${mesa[@]/#/--exclude=}" device | xz -T0 -8 >device-pack/device.tar.xz
  du -sh device-pack
fi
if [[ $ws == 1 ]]; then
  mkdir -p device-pack
  tar -cf - --exclude=device/glibc device | xz -T0 -6 >device-pack/workstation.tar.xz
  du -sh device-pack/workstation.tar.xz
fi
du -sh device
