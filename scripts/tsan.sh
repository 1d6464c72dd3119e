#!/usr/bin/env bash
# The ThreadSanitizer build (docs/RELIABILITY.md): the threaded suites — the build's TBB
# k-means and unit builders, the merge, the database's concurrent readers and writers, the CPU
# renderer and its loader threads — compiled with clang -fsanitize=thread in ./build-tsan, then
# run. TSan sees synchronisation only in instrumented code and Debian's libtbb is not (a 10-line
# parallel_for gives 57 false reports against it), so oneTBB itself is built with
# TBB_SANITIZE=thread into build-tsan/tbb from the source of the release Debian 12 ships
# (2021.8.0): SVX_TBB_SOURCE names an unpacked tree, otherwise the script fetches Debian's source
# package with `apt-get source` (adding a deb-src entry for the configured mirror when it has
# none; root only). Arguments go to ctest; by default the suites below.
#   scripts/tsan.sh                               # build, then -L 'core|db|pipeline|merge|render'
#   SVX_TBB_SOURCE=~/src/oneTBB scripts/tsan.sh -R Render
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
mkdir -p build-tsan
tbb_prefix=$root/build-tsan/tbb
if [ ! -f "$tbb_prefix/lib/cmake/TBB/TBBConfig.cmake" ]; then
  src=${SVX_TBB_SOURCE:-}
  if [ -z "$src" ]; then
    version=$(dpkg-query -W -f='${source:Version}' libtbb-dev)
    fetch=$root/build-tsan/tbb-source
    mkdir -p "$fetch"
    if ! (cd "$fetch" && apt-get source --download-only "onetbb=$version" > fetch.log 2>&1); then
      [ "$(id -u)" -eq 0 ] || { echo "tsan: need root to add a deb-src entry, or SVX_TBB_SOURCE" >&2; exit 2; }
      # The same mirrors and suites, for source packages: from Debian 12's deb822 sources,
      # or from one-line entries in sources.list.
      if [ -f /etc/apt/sources.list.d/debian.sources ]; then
        sed -n '/^Types: deb$/,/^$/p' /etc/apt/sources.list.d/debian.sources |
          sed 's/^Types: deb$/Types: deb-src/' > /etc/apt/sources.list.d/svx-deb-src.sources
      else
        grep -h '^deb ' /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null |
          sed 's/^deb /deb-src /' > /etc/apt/sources.list.d/svx-deb-src.list
      fi
      apt-get update -q > "$fetch/update.log" 2>&1
      (cd "$fetch" && apt-get source --download-only "onetbb=$version" > fetch.log 2>&1)
    fi
    rm -rf "$fetch/tree" && mkdir -p "$fetch/tree"
    tar -xf "$fetch"/onetbb_*.orig.tar.* -C "$fetch/tree" --strip-components=1
    src=$fetch/tree
  fi
  cmake -S "$src" -B build-tsan/tbb-build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DTBB_TEST=OFF -DTBB_STRICT=OFF \
    -DTBB_SANITIZE=thread -DCMAKE_INSTALL_PREFIX="$tbb_prefix" > build-tsan/tbb-configure.log
  cmake --build build-tsan/tbb-build -j "$(nproc)" > build-tsan/tbb-build.log
  cmake --install build-tsan/tbb-build > build-tsan/tbb-install.log
fi
flags="-fsanitize=thread -fno-omit-frame-pointer -g -O1"
# shellcheck disable=SC2086
cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread \
  -DTBB_DIR="$tbb_prefix/lib/cmake/TBB" -DCMAKE_BUILD_RPATH="$tbb_prefix/lib" \
  -DSVX_WITH_CUDA=OFF -DSVX_BUILD_VIEWER=OFF -DSVX_BUILD_BENCH=OFF \
  ${SVX_TSAN_CMAKE_ARGS:-} > build-tsan/configure.log
cmake --build build-tsan -j "$(nproc)" --target svx_core_tests svx_db_tests svx_pipeline_tests \
  svx_merge_tests svx_render_tests
export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1}
if [ $# -eq 0 ]; then set -- -L 'core|db|pipeline|merge|render'; fi
ctest --test-dir build-tsan --output-on-failure -j "$(nproc)" "$@"
