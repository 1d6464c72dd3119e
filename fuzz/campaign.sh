#!/usr/bin/env bash
# A long fuzz campaign (docs/RELIABILITY.md, "Fuzz campaigns"): each named target (default: all
# that CI runs) for up to RUNS executions (default 10⁶) or SECONDS (default 1800), whichever comes
# first, from a random seed, one target after another. Prints one Markdown row per target:
# executions, wall seconds, peak RSS, result. Needs the fuzz build (scripts/fuzz.sh).
#   fuzz/campaign.sh                      # every CI target, 10⁶ executions each
#   RUNS=100000 fuzz/campaign.sh nrrd raw
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# TIMEOUT_S: the per-input limit (libFuzzer -timeout). 60 s, not run_fuzzer.sh's 10: a niced campaign
# starved by a CI run beside it reported a 12-second "timeout" on an input that takes 0.6 s.
runs=${RUNS:-1000000} seconds=${SECONDS_CAP:-1800} timeout=${TIMEOUT_S:-60}
if [ $# -eq 0 ]; then  # the targets CTest labels fuzz (fuzz/CMakeLists.txt), as CI runs them
  # shellcheck disable=SC2046
  set -- $(ctest --test-dir "$root/build-fuzz" -L '^fuzz$' -N 2>/dev/null |
    sed -n 's/^ *Test *#[0-9]*: fuzz\.//p')
  [ $# -gt 0 ] || { echo "campaign.sh: no fuzz targets in build-fuzz (scripts/fuzz.sh)" >&2; exit 2; }
fi
echo "| target | executions | seconds | peak RSS MB | result |"
echo "|---|---|---|---|---|"
for t in "$@"; do
  start=$(date +%s)
  out=$(SVX_FUZZ_SEED=0 bash "$root/fuzz/run_fuzzer.sh" "$root/build-fuzz/fuzz/fuzz_$t" \
    "$root/fuzz/corpus/$t" "$seconds" -runs="$runs" -timeout="$timeout" 2>&1)
  status=$?
  execs=$(grep -m1 -o 'number_of_executed_units: [0-9]*' <<<"$out" | grep -o '[0-9]*$')
  rss=$(grep -m1 -o 'peak_rss_mb: *[0-9]*' <<<"$out" | grep -o '[0-9]*$')
  result=clean
  [ "$status" -ne 0 ] && result="FAILED: $(grep -m1 -o 'reproducer and log in .*' <<<"$out")"
  echo "| fuzz_$t | ${execs:-?} | $(($(date +%s) - start)) | ${rss:-?} | $result |"
done
