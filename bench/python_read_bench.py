"""Times svx Database.read of a box at level 0 (docs/PYTHON.md reports it).

    PYTHONPATH=build/python python3 bench/python_read_bench.py DB.svxdb [--size 256] [--repeat 5]

Each read is a fresh box position (so no brick is served from an earlier read of the same box);
prints every time and the best and median.
"""

import argparse
import statistics
import time

import svx

p = argparse.ArgumentParser()
p.add_argument("db")
p.add_argument("--size", type=int, default=256)
p.add_argument("--repeat", type=int, default=5)
p.add_argument("--level", type=int, default=0)
a = p.parse_args()
db = svx.open(a.db)
dims = db.levels[a.level]["dims"]
times = []
for i in range(a.repeat):
    lo = [(37 + i * 97) % (d - a.size + 1) for d in dims]
    t0 = time.perf_counter()
    v = db.read(a.level, (lo, [c + a.size for c in lo]))
    times.append(time.perf_counter() - t0)
    print(f"box {lo} +{a.size}: {times[-1]:.3f} s, {v.shape} {v.dtype}, {len(set(v.ravel()[::4096]))} values")
print(f"{a.db}: dims {db.header['dims']}, level {a.level}, {a.size}^3 box: best {min(times):.3f} s, "
      f"median {statistics.median(times):.3f} s over {a.repeat}")
