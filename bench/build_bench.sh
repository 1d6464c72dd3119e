#!/usr/bin/env bash
# End-to-end build benchmark (issue "Distributed out-of-core build", docs/RESULTS.md): on a
# generated ≥ 2-gigavoxel volume, labels and 8-bit intensities, measured in one run:
#   io-floor      reading the input once through the same reader (svx info --stats, 1 thread)
#   split-1r1t    split build, 1 rank × 1 thread              → Mvoxel/s per core
#   inner2-1r1t   the same with --inner-overlap 2 (M = 2 at every level, as format 1.0 built; the
#                 intensities' default since 2026-12-22)
#   inner0-1r1t   the same with --inner-overlap 0 (the labels' default; the intensities' before)
#   split-2r1t    split build, 2 ranks × 1 thread (mpirun)    → rank scaling
#   split-1r2t    split build, 1 rank × 2 threads             → thread scaling
#   nearest-1r1t  nearest pyramid, linear-1r1t linear pyramid → the split/linear cost ratio
#   split-limit   split build, 1 rank × 2 threads, --memory-limit (volume ≥ 4× the limit) → peak RSS
#   fixture-error-1t / fixture-threshold-1t   intensity only: the single-process build
#                 (bench/fixture_build.cpp, 1 thread) with the new error-fitted construction and
#                 the paper's threshold rule, side by side (issue 15)
# Every build's content CRC is recorded: the split builds must agree.
#
#   bench/build_bench.sh            env: DIMS (1280 → 2.1 Gvoxel), LIMIT (256M), OUT, WORK, BIN,
#                                   KINDS ("label intensity"), RUNS (all; e.g. "split-1r1t fixture")
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
DIMS=${DIMS:-1280}
LIMIT=${LIMIT:-256M}
BIN=${BIN:-$ROOT/build/app}
OUT=${OUT:-$ROOT/out/bench-build}
WORK=${WORK:-/tmp/svx-build-bench}
mkdir -p "$OUT" "$WORK"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
RESULTS=$OUT/results.jsonl
: >"$RESULTS"

record() {  # kind name seconds summary.json|-
  local kind=$1 name=$2 seconds=$3 summary=$4 crc=""
  if [[ $summary != - ]]; then
    crc=$("$BIN/svx" info "$WORK/$kind-$name.svxdb" --verify --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["verify"]["content_crc"])')
  fi
  python3 - "$kind" "$name" "$seconds" "$summary" "$crc" "$DIMS" >>"$RESULTS" <<'PY'
import json, sys
kind, name, seconds, summary, crc, dims = sys.argv[1:]
row = {"kind": kind, "run": name, "seconds": float(seconds), "voxels": int(dims) ** 3}
if summary != "-":
    s = json.load(open(summary))
    row.update(peak_rss_mib=s["peak_rss_mib"], output_bytes=s["output_bytes"],
               leaf_split_fraction=s["leaf_split_fraction"], memory_limit_mib=s["memory_limit_mib"],
               content_crc=crc)
row["mvoxels_per_s"] = row["voxels"] / row["seconds"] / 1e6
print(json.dumps(row))
PY
}

timed() {  # runs "$@", prints wall seconds
  local t0 t1
  t0=$(date +%s.%N)
  "$@" >/dev/null 2>>"$OUT/log.txt"
  t1=$(date +%s.%N)
  python3 -c "print($t1 - $t0)"
}

KINDS=${KINDS:-label intensity}
RUNS=${RUNS:-all}
wanted() { [[ $RUNS == all || " $RUNS " == *" $1 "* ]]; }
for kind in $KINDS; do
  vol=$WORK/$kind-$DIMS.nhdr
  if [[ ! -f $vol ]]; then
    echo "[build_bench] generating ${DIMS}³ $kind volume"
    "$BIN/svx" synth --preset intersecting --dims "$DIMS" --kind "$kind" -o "$vol" >>"$OUT/log.txt"
  fi
  echo "[build_bench] $kind: io floor"
  wanted io-floor && record "$kind" io-floor "$(timed "$BIN/svx" info "$vol" --stats)" -
  build() {  # name [mpirun prefix…] -- flags…
    local name=$1; shift
    wanted "$name" || return 0
    local prefix=()
    while [[ $1 != -- ]]; do prefix+=("$1"); shift; done
    shift
    echo "[build_bench] $kind: $name"
    local s
    s=$(timed "${prefix[@]}" "$BIN/svx-build" "$vol" --kind "$kind" -o "$WORK/$kind-$name.svxdb" --overwrite \
          --restart -q --summary-json "$WORK/$kind-$name.json" "$@")
    record "$kind" "$name" "$s" "$WORK/$kind-$name.json"
  }
  build split-1r1t -- --threads 1
  build inner2-1r1t -- --threads 1 --inner-overlap 2  # the paper's M = 2 at every level (format 1.0)
  build inner0-1r1t -- --threads 1 --inner-overlap 0 --inner-values median  # intensities' old default
  build split-2r1t mpirun -np 2 -- --threads 1
  build split-1r2t -- --threads 2
  build nearest-1r1t -- --threads 1 --reconstruction nearest
  build linear-1r1t -- --threads 1 --reconstruction linear
  build split-limit -- --threads 2 --memory-limit "$LIMIT"
  if [[ $kind == intensity ]] && wanted fixture; then
    for construction in error threshold; do
      name=fixture-$construction-1t
      echo "[build_bench] $kind: $name"
      s=$(timed "$(dirname "$BIN")/bench/svx_fixture_build" "$vol" --kind "$kind" --threads 1 \
            --construction "$construction" -o "$WORK/$kind-$name.svxdb")
      record "$kind" "$name" "$s" -
    done
  fi
  rm -f "$WORK"/$kind-*.svxdb
done

python3 - "$RESULTS" "$OUT/build_bench.md" "$DIMS" "$LIMIT" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
dims, limit = sys.argv[3], sys.argv[4]
with open(sys.argv[2], "w") as f:
    f.write(f"Volume: `svx synth --preset intersecting --dims {dims}` ({int(dims)**3/1e9:.2f} Gvoxel, u8); memory limit run: --memory-limit {limit}\n\n")
    f.write("| kind | run | seconds | Mvoxel/s | peak RSS MiB (per rank) | output MB | leaf split % | content CRC |\n|---|---|---|---|---|---|---|---|\n")
    for r in rows:
        rss = "/".join(f"{x:.0f}" for x in r.get("peak_rss_mib", [])) or "–"
        out = f"{r['output_bytes']/1e6:.1f}" if "output_bytes" in r else "–"
        split = f"{100*r['leaf_split_fraction']:.2f}" if "leaf_split_fraction" in r else "–"
        f.write(f"| {r['kind']} | {r['run']} | {r['seconds']:.1f} | {r['mvoxels_per_s']:.1f} | {rss} | {out} | {split} | {r.get('content_crc','–')} |\n")
    for kind in ("label", "intensity"):
        by = {r["run"]: r for r in rows if r["kind"] == kind}
        if {"fixture-error-1t", "fixture-threshold-1t"} <= by.keys():
            e, t = by["fixture-error-1t"], by["fixture-threshold-1t"]
            f.write(f"\n**{kind}, construction** (1 thread): error-fitted {e['mvoxels_per_s']:.1f} Mvoxel/s, "
                    f"threshold (the paper's) {t['mvoxels_per_s']:.1f} Mvoxel/s: new / old time = "
                    f"{e['seconds']/t['seconds']:.2f}×\n")
        if not {"split-1r1t", "split-2r1t", "linear-1r1t"} <= by.keys(): continue
        crcs = {by[k]["content_crc"] for k in by if k.startswith("split")}
        f.write(f"\n**{kind}**: {by['split-1r1t']['mvoxels_per_s']:.1f} Mvoxel/s per core (1 rank × 1 thread); "
                f"2 ranks / 1 rank = {by['split-1r1t']['seconds']/by['split-2r1t']['seconds']:.2f}×; "
                f"split / linear time = {by['split-1r1t']['seconds']/by['linear-1r1t']['seconds']:.2f}×; "
                f"split / I/O floor = {by['split-1r1t']['seconds']/by['io-floor']['seconds']:.1f}×; "
                f"split builds agree: {'yes' if len(crcs) == 1 else 'NO'} ({', '.join(sorted(crcs))})\n")
print(open(sys.argv[2]).read())
PY
