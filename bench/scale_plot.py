#!/usr/bin/env python3
"""Time per voxel against volume size, from bench/scale_run.sh's rows (docs/SCALING.md).

    bench/scale_plot.py OUT.png RESULTS.jsonl [RESULTS.jsonl ...]

Two panels: core-ns per voxel (the whole mpirun, and the build alone as svx-build reports it,
without MPI start-up) and database bytes per voxel (how much content the scene has per voxel:
the work the build does scales with it, not with the voxel count alone).
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

out, paths = sys.argv[1], sys.argv[2:]
if not paths:
    sys.exit("scale_plot: give OUT.png and at least one results.jsonl")
rows = [json.loads(l) for p in paths for l in open(p) if l.strip()]
fig, (ax_t, ax_d) = plt.subplots(1, 2, figsize=(10, 4))
for kind, colour in (("label", "tab:blue"), ("intensity", "tab:orange")):
    rs = sorted((r for r in rows if r["kind"] == kind), key=lambda r: r["voxels"])
    if not rs:
        continue
    v = [r["voxels"] for r in rs]
    cores = [r["ranks"] * r["threads"] for r in rs]
    wall = [r["ns_per_voxel_core"] for r in rs]
    build = [r["build_seconds"] * c / n * 1e9 for r, c, n in zip(rs, cores, v)]
    ax_t.plot(v, wall, "o-", color=colour, label=f"{kind}: mpirun wall")
    ax_t.plot(v, build, "s--", color=colour, label=f"{kind}: build only")
    ax_d.plot(v, [r["output_bytes"] / r["voxels"] for r in rs], "o-", color=colour, label=kind)
    for x, r in zip(v, rs):
        ax_t.annotate(f"{r['dims']}³", (x, build[rs.index(r)]), textcoords="offset points",
                      xytext=(4, -10), fontsize=7)
for ax in (ax_t, ax_d):
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("voxels")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
ax_t.set_ylabel("core-ns per voxel")
ax_t.set_title("time per voxel (16 ranks × 1 thread)", fontsize=9)
ax_d.set_ylabel("database bytes per voxel")
ax_d.set_title("content per voxel of the scene", fontsize=9)
fig.tight_layout()
fig.savefig(out, dpi=120)
print(f"scale_plot: wrote {out}")
