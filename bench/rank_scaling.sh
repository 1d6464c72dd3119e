#!/usr/bin/env bash
# Rank scaling of the distributed build on one many-core host (docs/RESULTS.md): one generated
# label and one 8-bit intensity volume, each built with svx-build under mpirun on R ranks of
# THREADS TBB threads for every R in RANKS. Per run: the build's seconds (as svx-build reports
# them) and the whole mpirun's, Mvoxel/s,
# speed-up and parallel efficiency against the first R, the largest rank's peak RSS and the
# database's content CRC — which must be one per kind, whatever R.
#
#   bench/rank_scaling.sh    env: RANKS ("1 2 4 8 16"), THREADS (1), LABEL_DIMS (1024),
#                            INTENSITY_DIMS (640), BIN (build/app), OUT (out/rank-scaling),
#                            WORK (/tmp/svx-rank-scaling),
#                            SCENE (intersecting | skewed: every shape in the lowest 30 % of z,
#                            bench/skewed_scene.py), INPUT (file: an NRRD written by svx synth |
#                            synth: the same scene evaluated on the fly, no input file)
# On a lent machine without Open MPI: scripts/package-device.sh --mpi here, then
#   source device/mpi/env.sh && BIN=device/app bash bench/rank_scaling.sh
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
RANKS=${RANKS:-1 2 4 8 16}
THREADS=${THREADS:-1}
LABEL_DIMS=${LABEL_DIMS:-1024}
INTENSITY_DIMS=${INTENSITY_DIMS:-640}
BIN=$(cd "${BIN:-$ROOT/build/app}" && pwd)
OUT=${OUT:-$ROOT/out/rank-scaling}
WORK=${WORK:-/tmp/svx-rank-scaling}
SCENE=${SCENE:-intersecting}
INPUT=${INPUT:-file}
[[ $SCENE == intersecting || $SCENE == skewed ]] || { echo "rank_scaling: SCENE must be intersecting or skewed" >&2; exit 2; }
[[ $INPUT == file || $INPUT == synth ]] || { echo "rank_scaling: INPUT must be file or synth" >&2; exit 2; }
mkdir -p "$OUT" "$WORK"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
RESULTS=$OUT/results.jsonl
: >"$RESULTS"
cores=$(nproc)

for kind in label intensity; do
  dims=$LABEL_DIMS
  [[ $kind == intensity ]] && dims=$INTENSITY_DIMS
  if [[ $SCENE == skewed ]]; then
    scene=$WORK/skewed-$kind-$dims.toml
    python3 "$ROOT/bench/skewed_scene.py" "$dims" "$kind" "$scene"
    synth_args=("$scene")
    vol=synth:$scene
  else
    synth_args=(--preset intersecting --dims "$dims" --kind "$kind")
    vol=synth:preset=intersecting:dims=$dims:kind=$kind:type=u8
  fi
  if [[ $INPUT == file ]]; then
    vol=$WORK/$SCENE-$kind-$dims.nhdr
    [[ -f $vol ]] || "$BIN/svx" synth "${synth_args[@]}" -o "$vol" >/dev/null
  fi
  for r in $RANKS; do
    oversubscribe=()
    ((r * THREADS > cores)) && oversubscribe=(--oversubscribe)
    db=$WORK/$kind-$r.svxdb
    t0=$(date +%s.%N)
    mpirun -np "$r" "${oversubscribe[@]}" --bind-to none -x LD_LIBRARY_PATH \
      "$BIN/svx-build" "$vol" --kind "$kind" -o "$db" --overwrite --restart -q --threads "$THREADS" \
      --summary-json "$WORK/$kind-$r.json" >>"$OUT/log.txt" 2>&1 || {
      echo "rank_scaling: $kind on $r ranks failed; the end of $OUT/log.txt:" >&2
      tail -20 "$OUT/log.txt" >&2
      exit 1
    }
    t1=$(date +%s.%N)
    crc=$("$BIN/svx" info "$db" --verify --json |
      python3 -c 'import json,sys; print(json.load(sys.stdin)["verify"]["content_crc"])')
    python3 - "$kind" "$dims" "$r" "$THREADS" "$t0" "$t1" "$WORK/$kind-$r.json" "$crc" "$SCENE" "$INPUT" >>"$RESULTS" <<'PY'
import json, sys
kind, dims, ranks, threads, t0, t1, summary, crc, scene, source = sys.argv[1:]
s = json.load(open(summary))
voxels = int(dims) ** 3
ph = s["phase_seconds"]
print(json.dumps({"kind": kind, "scene": scene, "input": source, "dims": int(dims),
                  "ranks": int(ranks), "threads": int(threads),
                  "wall_seconds": float(t1) - float(t0), "seconds": s["seconds"],
                  "mvoxels_per_s": voxels / s["seconds"] / 1e6,
                  "levels": ph["levels"], "rank_busy": ph["rank_busy"], "rank_wait": ph.get("rank_wait"),
                  "rank_balance": s["rank_balance"], "assembly": ph["assembly"],
                  "input_read_ratio": s["input_read_ratio"],
                  # the commit notices: per rank, segments read on a notice and whole-directory
                  # reads (the fallback after a second without news)
                  "rank_segment_refreshes": s.get("rank_segment_refreshes"),
                  "rank_directory_refreshes": s.get("rank_directory_refreshes"),
                  "peak_rss_mib": max(s["peak_rss_mib"]), "output_bytes": s["output_bytes"],
                  "content_crc": crc}))
PY
    rm -rf "$db" "$db".*
    tail -1 "$RESULTS"
  done
done

python3 - "$RESULTS" "$cores" <<'PY' | tee "$OUT/table.md"
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
print(f"{sys.argv[2]} cores; mpirun -np R svx-build --threads T. seconds: the build as svx-build "
      "reports it (MPI start-up excluded; wall: the whole mpirun); busy: the least and most busy "
      "rank (building units, not waiting); balance: least / most busy; assembly: rank 0 writing "
      "the database; segment / directory reads: the ranks' totals of segments read on a commit "
      "notice and of whole work-directory reads\n")
print("| kind | scene | input | volume | ranks × threads | seconds | wall | Mvoxel/s | speed-up | efficiency | busy min–max s | balance | assembly s | segment / directory reads | peak RSS MiB | content CRC |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for kind in ("label", "intensity"):
    rs = [r for r in rows if r["kind"] == kind]
    if not rs:
        continue
    base = rs[0]
    for r in rs:
        up = base["seconds"] / r["seconds"]
        eff = up * base["ranks"] / r["ranks"]
        print(f"| {kind} | {r['scene']} | {r['input']} | {r['dims']}³ | {r['ranks']} × {r['threads']} | "
              f"{r['seconds']:.2f} | {r['wall_seconds']:.2f} | {r['mvoxels_per_s']:.1f} | {up:.2f}× | "
              f"{eff:.0%} | {min(r['rank_busy']):.2f}–{max(r['rank_busy']):.2f} | "
              f"{r['rank_balance']:.0%} | {r['assembly']:.2f} | "
              f"{sum(r.get('rank_segment_refreshes') or [0])} / "
              f"{sum(r.get('rank_directory_refreshes') or [0])} | "
              f"{r['peak_rss_mib']:.0f} | {r['content_crc']} |")
    crcs = {r["content_crc"] for r in rs}
    print(f"\n{kind}: {'one content CRC for every rank count' if len(crcs) == 1 else 'CONTENT CRCs DIFFER: ' + ', '.join(sorted(crcs))}\n")
PY
