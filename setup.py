"""Builds the extension module svx with the project's CMake (target svx_python) for the
interpreter that runs pip, and hands it to setuptools (pyproject.toml, docs/PYTHON.md).

SVX_BUILD_DIR names a CMake build directory to build in (an existing one is reused: only
svx_python and what it links are built); default build-python/ in the source tree, configured
with the tests, benchmarks and viewer off."""

import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

SOURCE = Path(__file__).resolve().parent


def project_version():
    text = (SOURCE / "CMakeLists.txt").read_text()
    return re.search(r"project\(svx VERSION ([0-9.]+)", text).group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = Path(os.environ.get("SVX_BUILD_DIR", SOURCE / "build-python")).resolve()
        if not (build / "CMakeCache.txt").exists():
            subprocess.check_call(
                ["cmake", "-S", str(SOURCE), "-B", str(build), "-G", "Ninja",
                 "-DCMAKE_BUILD_TYPE=Release", f"-DPython3_EXECUTABLE={sys.executable}",
                 "-DSVX_BUILD_TESTS=OFF", "-DSVX_BUILD_BENCH=OFF", "-DSVX_BUILD_VIEWER=OFF"])
        subprocess.check_call(["cmake", "--build", str(build), "--target", "svx_python"])
        suffix = sysconfig.get_config_var("EXT_SUFFIX")
        built = build / "python" / f"svx{suffix}"
        if not built.exists():
            found = ", ".join(p.name for p in (build / "python").glob("svx*.so")) or "none"
            raise RuntimeError(
                f"{build}/python has no svx{suffix} for {sys.executable} (found: {found}); "
                f"the build directory was configured for another Python: set SVX_BUILD_DIR to "
                f"a new directory, or configure it with -DPython3_EXECUTABLE={sys.executable}")
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built, target)


setup(
    version=project_version(),
    ext_modules=[Extension("svx", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    # setuptools' own work files, away from CMake's build/.
    options={"build": {"build_base": "build-python/setuptools"},
             "egg_info": {"egg_base": "build-python"}},
)
