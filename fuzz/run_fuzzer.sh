#!/usr/bin/env bash
# Runs one libFuzzer target for a bounded time on a scratch copy of its committed seed corpus
# (the seeds stay as committed). Fails on any crash, sanitizer report, leak, timeout (a hang:
# one input over 10 s) or out-of-memory input, leaving the reproducer in the scratch directory.
# The search is seeded with SVX_FUZZ_SEED (default 1), so CI's bounded run of a commit walks the
# same inputs every time and a failure there reproduces; long campaigns pass SVX_FUZZ_SEED=0
# (a random seed each run) to explore further (docs/RELIABILITY.md).
# Usage: run_fuzzer.sh BINARY SEED_DIR SECONDS [extra libFuzzer flags]
set -euo pipefail
binary=$1 seeds=$2 seconds=$3
shift 3
# Before the cd below: a relative $0 (bash fuzz/run_fuzzer.sh) names the repository from here.
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/svx-fuzz-$(basename "$binary").XXXXXX")
mkdir -p "$work/corpus"
cp -r "$seeds"/. "$work/corpus/" 2>/dev/null || true
cd "$work"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/scripts/lsan.supp}
# libhdf5 itself asks malloc for sizes read from a damaged file (up to terabytes) and handles a
# NULL return as an error, which is what malloc gives it in production: let ASan return NULL
# there too, and keep libFuzzer's malloc limit out of the way, for that target only.
case $(basename "$binary") in
  fuzz_hdf5)
    ASAN_OPTIONS="$ASAN_OPTIONS:allocator_may_return_null=1"
    set -- -malloc_limit_mb=1048576 "$@"
    ;;
esac
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export TMPDIR=$work
status=0
"$binary" -seed="${SVX_FUZZ_SEED:-1}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
  -print_final_stats=1 "$@" corpus > log.txt 2>&1 || status=$?
grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb|^#[0-9]+.*DONE" log.txt || true
# -fork=N (a campaign over several cores): the parent's last status line counts every job's units.
grep -E "^#[0-9]+: .* job: " log.txt | tail -1 || true
if [ "$status" -ne 0 ]; then
  tail -60 log.txt
  echo "run_fuzzer: $(basename "$binary") FAILED (status $status); reproducer and log in $work"
  exit 1
fi
rm -rf "$work"
