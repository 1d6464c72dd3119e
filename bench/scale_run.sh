#!/usr/bin/env bash
# The scale run of issue 13 on one many-core host (the lent 16-core machine; its CPUs and disk
# are the point, no GPU): labels and 8-bit intensities from the procedural input (svx-build
# synth:preset=$PRESET, evaluated on the fly: no input disk), under --memory-limit, on
# RANKS MPI ranks × THREADS threads. Per build: wall time, time per voxel, peak RSS per rank
# against the limit, the work directory's bytes (scratch) and files at the assembly, the
# database's bytes, the share of time in the assembly, the assembly's MB/s against `dd
# conv=fsync` on the same disk (measured in the same call), the ranks' balance and a content
# CRC.
#
#   bench/scale_run.sh SIZES [KINDS]    e.g. bench/scale_run.sh "512 1024 2048"
#                                             bench/scale_run.sh 4096 label
#   env: PRESET (intersecting; tiled: the same content per voxel at every size, so time per
#        voxel measures the system, not the scene's surface-to-volume ratio, which falls as 1/D
#        for intersecting), RANKS (16), THREADS (1), LIMIT (per rank, 512M), BIN (build/app),
#        OUT (out/scale-run),
#        WORK (scratch on the disk under test: out/scale-work), DD_MIB (2048), CALL_S (570: a
#        build still running then is stopped — its committed units stay — and the next call of
#        the same command resumes it; the seconds of every attempt add up)
#
# Rows go to $OUT/results.jsonl (appended, one per finished build) and $OUT/table.md (every row
# so far). On the lent machine without Open MPI: scripts/package-device.sh --mpi here, then
#   source device/mpi/env.sh && BIN=device/app OUT=$OUT bash bench/scale_run.sh 1024
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SIZES=${1:?usage: bench/scale_run.sh SIZES [KINDS]}
KINDS=${2:-label intensity}
RANKS=${RANKS:-16}
THREADS=${THREADS:-1}
PRESET=${PRESET:-intersecting}
LIMIT=${LIMIT:-512M}
BIN=$(cd "${BIN:-$ROOT/build/app}" && pwd)
OUT=${OUT:-$ROOT/out/scale-run}
WORK=${WORK:-$ROOT/out/scale-work}
DD_MIB=${DD_MIB:-2048}
CALL_S=${CALL_S:-570}
mkdir -p "$OUT" "$WORK"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
start=$(date +%s)
cores=$(nproc)
oversubscribe=()
((RANKS * THREADS > cores)) && oversubscribe=(--oversubscribe)

# The disk's sequential write speed, as the database is written: one file, fsynced.
dd_out=$(dd if=/dev/zero of="$WORK/dd.tmp" bs=1M count="$DD_MIB" conv=fsync 2>&1 | tail -1)
rm -f "$WORK/dd.tmp"
dd_mbps=$(python3 -c "import re,sys; t=sys.argv[1]; m=re.search(r'([0-9.]+) s,', t); print(round($DD_MIB*1048576/float(m.group(1))/1e6, 1))" "$dd_out")
echo "scale_run: dd conv=fsync $DD_MIB MiB on $WORK: $dd_mbps MB/s ($dd_out)"

for size in $SIZES; do
  for kind in $KINDS; do
    id=$PRESET-$kind-$size
    db=$WORK/$id.svxdb
    attempts=$WORK/$id.attempts
    left=$((CALL_S - ($(date +%s) - start)))
    if ((left < 30)); then
      echo "scale_run: $id not started: this call's time is spent; rerun the same command" >&2
      exit 3
    fi
    # --overwrite on the first attempt only: it starts over, discarding the work directory that a
    # later attempt resumes from (until 2026-12-22 every attempt passed it, so no 4096³
    # intensity build that needed two calls could ever finish).
    fresh=()
    [[ -f $attempts ]] || fresh=(--overwrite)
    t0=$(date +%s.%N)
    set +e
    timeout -k 15 "$left" mpirun -np "$RANKS" "${oversubscribe[@]}" --bind-to none -x LD_LIBRARY_PATH \
      "$BIN/svx-build" "synth:preset=$PRESET:dims=$size:kind=$kind:type=u8" --kind "$kind" \
      -o "$db" "${fresh[@]}" -q --threads "$THREADS" --memory-limit "$LIMIT" \
      --summary-json "$WORK/$id.json" >>"$OUT/log.txt" 2>&1
    rc=$?
    set -e
    t1=$(date +%s.%N)
    python3 -c "print(float('$t1') - float('$t0'))" >>"$attempts"
    if ((rc != 0)); then
      units=$("$BIN/svx" info "$db.work" 2>/dev/null | grep 'committed units' || echo "no work directory")
      echo "scale_run: $id stopped (exit $rc) after $(tail -1 "$attempts") s ($units);" \
        "rerun the same command to resume it (end of $OUT/log.txt below)" >&2
      tail -5 "$OUT/log.txt" >&2
      exit 3
    fi
    crc=$("$BIN/svx" info "$db" --verify --json |
      python3 -c 'import json,sys; print(json.load(sys.stdin)["verify"]["content_crc"])')
    python3 - "$kind" "$size" "$RANKS" "$THREADS" "$LIMIT" "$WORK/$id.json" "$attempts" "$crc" "$dd_mbps" "$PRESET" \
      >>"$OUT/results.jsonl" <<'PY'
import json, sys
kind, size, ranks, threads, limit, summary, attempts, crc, dd_mbps, preset = sys.argv[1:]
s = json.load(open(summary))
walls = [float(l) for l in open(attempts) if l.strip()]
voxels = int(size) ** 3
ph = s["phase_seconds"]
wall = sum(walls)
print(json.dumps({
    "preset": preset, "kind": kind, "dims": int(size), "voxels": voxels, "ranks": int(ranks), "threads": int(threads),
    "memory_limit_mib": s["memory_limit_mib"], "attempts": len(walls), "wall_seconds": wall,
    "build_seconds": s["seconds"], "ns_per_voxel": wall / voxels * 1e9,
    "ns_per_voxel_core": wall * int(ranks) * int(threads) / voxels * 1e9,
    "peak_rss_mib": s["peak_rss_mib"], "work_bytes": s["work_bytes"], "work_files": s["work_files"],
    "output_bytes": s["output_bytes"], "levels_seconds": ph["levels"],
    "assembly_seconds": ph["assembly"], "assembly_share": ph["assembly"] / s["seconds"],
    "assembly_threads": s.get("assembly_threads"),
    "assembly_mbps": s["output_bytes"] / ph["assembly"] / 1e6 if ph["assembly"] > 0 else 0,
    "dd_fsync_mbps": float(dd_mbps), "rank_busy": ph["rank_busy"], "rank_wait": ph.get("rank_wait"), "rank_balance": s["rank_balance"],
    "rank_segment_refreshes": s.get("rank_segment_refreshes"),
    "rank_directory_refreshes": s.get("rank_directory_refreshes"),
    "units_built": s["units_built"], "units_resumed": s["units_resumed"], "content_crc": crc}))
PY
    rm -rf "$db" "$db".* "$attempts"
    tail -1 "$OUT/results.jsonl"
  done
done

python3 - "$OUT/results.jsonl" "$cores" <<'PY' | tee "$OUT/table.md"
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
print(f"{sys.argv[2]} cores; mpirun -np R svx-build synth:preset=P:dims=D:kind=K:type=u8 "
      "--threads T --memory-limit L. wall: every attempt's mpirun; ns/voxel·core: wall × R × T / "
      "voxels; RSS: the largest rank's peak (limit + 150 MiB is the target); scratch: the work "
      "directory at the assembly; assembly MB/s: database bytes / assembly seconds, against dd "
      "conv=fsync on the same disk in the same call\n")
print("| preset | kind | volume | R × T | limit MiB | wall s | ns/voxel·core | max RSS MiB | scratch GB | work files | files/Tvoxel | database GB | assembly share | assembly MB/s | dd MB/s | balance | CRC |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    print(f"| {r.get('preset', 'intersecting')} | {r['kind']} | {r['dims']}³ | {r['ranks']} × {r['threads']} | {r['memory_limit_mib']:.0f} | "
          f"{r['wall_seconds']:.1f}{' (' + str(r['attempts']) + ' calls)' if r['attempts'] > 1 else ''} | "
          f"{r['ns_per_voxel_core']:.1f} | {max(r['peak_rss_mib']):.0f} | {r['work_bytes'] / 1e9:.2f} | "
          f"{r['work_files']} | {r['work_files'] / r['voxels'] * 1e12:.0f} | {r['output_bytes'] / 1e9:.2f} | "
          f"{r['assembly_share']:.0%} | {r['assembly_mbps']:.0f} | {r['dd_fsync_mbps']:.0f} | "
          f"{r['rank_balance']:.0%} | {r['content_crc']} |")
for preset in sorted({r.get("preset", "intersecting") for r in rows}):
    for kind in ("label", "intensity"):
        ks = {r["dims"]: r for r in rows
              if r["kind"] == kind and r.get("preset", "intersecting") == preset}
        if 1024 in ks and max(ks) > 1024:
            a, d = ks[1024]["ns_per_voxel_core"], max(ks)
            print(f"\n{preset} {kind}: time per voxel {d}³ / 1024³ = "
                  f"{ks[d]['ns_per_voxel_core'] / a:.2f} (target within ±15 %)")
PY
