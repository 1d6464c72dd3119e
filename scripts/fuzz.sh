#!/usr/bin/env bash
# The fuzz and sanitizer build: clang with libFuzzer, AddressSanitizer and UndefinedBehavior-
# Sanitizer on every svx library, in ./build-fuzz (the main ./build stays gcc). Builds the fuzz
# targets (fuzz/) and, with SVX_SANITIZE_TESTS=1, every test suite that needs no GPU, window,
# Python or Slurm (and the programs the app and MPI tests run); then runs the tests given as
# ctest arguments, by default `-L fuzz` (each target SVX_FUZZ_SECONDS, default 15 s; fuzz_hdf5 is
# labelled known-libhdf5). CI (.ci/run) runs the fuzz targets and those suites.
#   scripts/fuzz.sh                                          # build, then every fuzz target
#   SVX_SANITIZE_TESTS=1 scripts/fuzz.sh -L 'io|pipeline'    # the sanitized suites of those labels
# Extra CMake options in SVX_FUZZ_CMAKE_ARGS (e.g. -DSVX_FUZZ_SECONDS=600).
set -euo pipefail
cd "$(dirname "$0")/.."
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
flags="$flags -fno-omit-frame-pointer -g -O1"
# shellcheck disable=SC2086
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DSVX_WITH_CUDA=OFF -DSVX_BUILD_VIEWER=OFF -DSVX_BUILD_BENCH=OFF -DSVX_BUILD_FUZZERS=ON \
  ${SVX_FUZZ_CMAKE_ARGS:-} > build-fuzz-configure.log.tmp && mv build-fuzz-configure.log.tmp build-fuzz/configure.log
targets=(svx_fuzzers)  # every fuzz target (fuzz/CMakeLists.txt lists them)
# The sanitized test suites only when asked (they double the build): SVX_SANITIZE_TESTS=1.
if [ "${SVX_SANITIZE_TESTS:-0}" = 1 ]; then
  targets+=(svx_core_tests svx_io_tests svx_db_tests svx_partition_tests svx_pipeline_tests
    svx_merge_tests svx_synth_tests svx_render_tests svx_accuracy_tests svx_stability_tests
    svx_app_tests svx svx-build svx-render)
fi
cmake --build build-fuzz -j "$(nproc)" --target "${targets[@]}"
# fast_unwind_on_malloc=0: Open MPI's components are built without frame pointers, so the fast
# unwinder stops inside them and their allocations show only "<unknown module>" frames (dlopened,
# unloaded before the leak check), which no suppression can name; the full unwinder reaches the
# libmpi / libopen-pal frames below them that scripts/lsan.supp names. svx's own leaks are still
# reported (docs/RELIABILITY.md).
# intercept_tls_get_addr=0: LeakSanitizer of clang 14 records the dynamic TLS blocks of
# dlopened libraries (Open MPI's components) through __tls_get_addr and, on Debian 12's glibc
# 2.36, sometimes a bogus one ("DTLS 11 at 0x40b6-0x4000051b8"); its tracer then crashes at exit
# ("Tracer caught signal 11") and every sanitized svx-build exits 134. Which binaries hit it
# varies with the link (29 tests failed on some commits, none on others). Without the
# interception dynamic TLS is not scanned; the executable's own thread_local storage (static
# TLS) still is, and leaks are still found (docs/RELIABILITY.md).
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:fast_unwind_on_malloc=0:intercept_tls_get_addr=0}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/scripts/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
if [ $# -eq 0 ]; then set -- -L fuzz; fi
ctest --test-dir build-fuzz --output-on-failure -j "$(nproc)" "$@"
