#!/usr/bin/env python3
"""The projection of docs/SCALING.md: wall time, scratch, work-directory files and database size
of a 1 TB build on N nodes of C cores, from measured per-voxel costs and named assumptions.
Every input is a flag; the defaults are the figures docs/SCALING.md names (and says where from).

    bench/scale_projection.py [--results out/scale-run/results.jsonl] [--label-ns 24.5] ...

With --results, the per-voxel core costs, database and scratch bytes per voxel are taken from
the largest build of each kind in bench/scale_run.sh's rows instead of the defaults.
"""
import argparse, json, math

p = argparse.ArgumentParser()
p.add_argument("--results")
p.add_argument("--label-ns", type=float, default=24.5, help="core-ns per voxel, labels")
p.add_argument("--intensity-ns", type=float, default=104.0, help="core-ns per voxel, intensities")
p.add_argument("--label-db-bytes", type=float, default=0.113, help="database bytes per voxel, labels")
p.add_argument("--intensity-db-bytes", type=float, default=0.348, help="database bytes per voxel, intensities")
p.add_argument("--scratch-per-db", type=float, default=0.56, help="work-directory bytes / database bytes")
p.add_argument("--efficiency", type=float, default=0.80, help="parallel efficiency at the node count")
p.add_argument("--fs-read-gbps", type=float, default=20.0, help="file system, aggregate read GB/s")
p.add_argument("--assembly-mbps", type=float, default=300.0, help="rank 0 writing the database, MB/s")
p.add_argument("--cores", type=int, default=32)
p.add_argument("--brick-edge", type=int, default=64, help="voxels per leaf node edge (S·N)")
p.add_argument("--tile", type=int, default=0, help="nodes per unit (0: whole rows); units, not files")
p.add_argument("--ranks-per-node", type=int, default=32, help="MPI ranks per node (one segment file each)")
p.add_argument("--runs", type=int, default=1, help="runs of the build (first + resumes): segments per rank")
a = p.parse_args()
cost = {"label": a.label_ns, "intensity": a.intensity_ns}
db_bpv = {"label": a.label_db_bytes, "intensity": a.intensity_db_bytes}
scratch = {"label": a.scratch_per_db, "intensity": a.scratch_per_db}
if a.results:
    rows = [json.loads(l) for l in open(a.results) if l.strip()]
    for kind in cost:
        ks = sorted((r for r in rows if r["kind"] == kind), key=lambda r: r["voxels"])
        if ks:
            r = ks[-1]
            cost[kind] = r["ns_per_voxel_core"]
            db_bpv[kind] = r["output_bytes"] / r["voxels"]
            scratch[kind] = r["work_bytes"] / max(1, r["output_bytes"])

def depths(edge_voxels):
    n, d = math.ceil(edge_voxels / a.brick_edge), 1  # leaf nodes per axis
    while n > 1:
        n, d = math.ceil(n / 2), d + 1
    return d

def files(edge_voxels, ranks):
    # docs/FORMAT.md §11 (work layout 3): one segment per rank and run, plan.json, index, one
    # queue file per depth — whatever the number of units (and so whatever --tile).
    return ranks * a.runs + 2 + depths(edge_voxels)

print("| input | voxels | kind | nodes × cores | compute s | read s | assembly s | wall s | bottleneck | database GB | scratch GB | work files | files/Tvoxel |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for name, bytes_per_voxel in (("1 TB u8", 1), ("1 TB u16", 2)):
    voxels = 1e12 / bytes_per_voxel
    edge = voxels ** (1 / 3)
    for kind in ("label", "intensity"):
        for nodes in (8, 32, 128):
            cores = nodes * a.cores
            compute = voxels * cost[kind] * 1e-9 / (cores * a.efficiency)
            read = 1e12 / (a.fs_read_gbps * 1e9)
            db = voxels * db_bpv[kind]
            assembly = db / (a.assembly_mbps * 1e6)
            # Reading overlaps computing (each rank reads its unit, then builds it); the assembly
            # follows both.
            wall = max(compute, read) + assembly
            stage = max((compute, "compute"), (read, "input read"), (assembly, "assembly"))[1]
            f = files(edge, nodes * a.ranks_per_node)
            print(f"| {name} | {voxels:.2e} | {kind} | {nodes} × {a.cores} | {compute:.0f} | {read:.0f} | "
                  f"{assembly:.0f} | {wall:.0f} | {stage} | {db / 1e9:.0f} | {db * scratch[kind] / 1e9:.0f} | "
                  f"{f} | {f / voxels * 1e12:.0f} |")
