"""`pip install .` end to end (CTest python.pip_install, docs/PYTHON.md): installs the module
from the source tree into a fresh target folder with pip (offline: --no-build-isolation, the
build directory SVX_BUILD_DIR reused), then imports it from there alone in a new interpreter,
builds a small database with it and reads a box back."""

import os
import subprocess
import sys
import tempfile
from pathlib import Path

source = Path(os.environ["SVX_SOURCE_DIR"])
with tempfile.TemporaryDirectory() as tmp:
    target = Path(tmp) / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-build-isolation", "--no-deps",
                    "--no-index", "--target", str(target), str(source)], check=True)
    dist = sorted(p.name for p in target.glob("svx-*.dist-info"))
    assert dist, f"pip left no svx-*.dist-info in {target}: {sorted(os.listdir(target))}"
    check = f"""
import numpy as np, pathlib, svx
assert pathlib.Path(svx.__file__).parent == pathlib.Path({str(target)!r}), svx.__file__
v = np.zeros((16, 16, 16), np.uint8); v[:, :, 8:] = 7
v.tofile({tmp!r} + "/v.raw")
pathlib.Path({tmp!r} + "/v.raw.nhdr").write_text(
    "NRRD0004\\ntype: uint8\\ndimension: 3\\nsizes: 16 16 16\\nencoding: raw\\ndata file: v.raw\\n")
svx.build({tmp!r} + "/v.raw.nhdr", {tmp!r} + "/v.svxdb", kind="label")
db = svx.open({tmp!r} + "/v.svxdb")
got = db.read(level=0, box=((0, 0, 0), (16, 16, 16)))
assert (got == v).all(), "level 0 differs from the source"
print("pip-installed svx", svx.__file__, "read", got.shape)
"""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(target)
    subprocess.run([sys.executable, "-c", check], check=True, env=env, cwd=tmp)
    print("ok:", dist[0])
