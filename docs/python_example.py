"""Notebook-style tour of the svx Python module (docs/PYTHON.md): build a database from a volume
shipped in data/, open it, look at three orthogonal slices of two levels and a render.

    PYTHONPATH=build/python python3 docs/python_example.py [OUT_DIR]

Writes OUT_DIR/torso.svxdb (default: a temporary folder) and docs/python_example.png.
"""

import pathlib
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import svx

root = pathlib.Path(__file__).resolve().parent.parent
out_dir = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="svx-"))
db_path = out_dir / "torso.svxdb"

# %% Build (one process; the same options as svx-build's flags).
summary = svx.build(str(root / "data" / "torsoLabel.nii.gz"), str(db_path), kind="label",
                    overwrite=True)
print(f"built {db_path}: {summary['voxels']} voxels, {summary['depth_count']} levels, "
      f"{summary['seconds']:.2f} s")

# %% Open: header, levels, metadata and histogram are plain Python data.
db = svx.open(str(db_path))
print("dims", db.header["dims"], "N", db.header["block_width"], "S", db.header["brick_size"])
for level in db.levels:
    print(f"  level {level['level']}: {level['dims']} voxels of {level['voxel_width']}, "
          f"{level['nodes']} nodes ({level['constant_nodes']} constant)")
counts = np.array(db.histogram["counts"])
print("labels present:", np.nonzero(counts)[0].tolist())

# %% Three orthogonal slices through the liver's centre (label 6), at level 0 (full resolution)
# and level 2 (voxels 4 source voxels wide): the slice index at level L is the source index >> L.
full = db.read(0)  # indexed [z, y, x], sample values (here the labels)
centre = [int(c.mean()) for c in np.nonzero(full == 6)]
levels = (0, 2)
fig, axes = plt.subplots(len(levels) + 1, 3, figsize=(12, 11))
cmap = matplotlib.colors.ListedColormap(["black"] + [plt.get_cmap("tab20")(i) for i in range(19)])
for row, level in enumerate(levels):
    vol = db.read(level)
    z, y, x = (c >> level for c in centre)
    for col, (img, name) in enumerate([(vol[z], f"z = {z}"), (vol[:, y], f"y = {y}"),
                                       (vol[:, :, x], f"x = {x}")]):
        ax = axes[row, col]
        ax.imshow(img, cmap=cmap, vmin=0, vmax=19, origin="lower", interpolation="nearest",
                  aspect="auto")
        ax.set_title(f"level {level}: {name}")
        ax.set_xticks([])
        ax.set_yticks([])

# %% A render with the database's default transfer function, and one with two organs only.
img = svx.render(db, camera={"azimuth": 200, "elevation": 25, "distance": 1.3}, width=480,
                 height=360)
axes[2, 0].imshow(np.clip(img[..., :3], 0, 1))  # premultiplied RGBA over black
axes[2, 0].set_title("render, default transfer function")
tf = {"type": "label", "labels": [{"value": 6, "color": [0.8, 0.3, 0.2], "opacity": 1.0},
                                  {"value": 2, "color": [0.2, 0.5, 0.9], "opacity": 1.0},
                                  {"value": 3, "color": [0.2, 0.8, 0.4], "opacity": 1.0}]}
img2 = svx.render(db, camera={"azimuth": 200, "elevation": 25, "distance": 1.3},
                  transfer_function=tf, width=480, height=360)
axes[2, 1].imshow(np.clip(img2[..., :3], 0, 1))
axes[2, 1].set_title("liver and kidneys (labels 6, 2, 3)")
axes[2, 2].bar(np.arange(1, 12), counts[1:12], color=[cmap(i) for i in range(1, 12)])
axes[2, 2].set_title("histogram (labels 1-11)")
axes[2, 2].set_yscale("log")
for ax in axes[2, :2]:
    ax.set_xticks([])
    ax.set_yticks([])
fig.tight_layout()
png = root / "docs" / "python_example.png"
fig.savefig(png, dpi=80)
print("wrote", png)
