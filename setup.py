"""Builds the Python package with CMake (pyproject.toml says how to install it).

The extension module identune._core and the package's files are laid out by the CMake
target identune_python_package in BUILD/python/identune; this copies that folder into the
wheel. BUILD is build/pip, configured like the release preset (the same flags, so that a
compiler cache filled by scripts/test.sh serves it) without the tests and benchmarks, for
the interpreter running this script.
"""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

ROOT = Path(__file__).resolve().parent


def project_version():
    text = (ROOT / "CMakeLists.txt").read_text()
    return re.search(r"project\(identune\s+VERSION\s+([0-9.]+)", text).group(1)


class CMakeBuildPy(build_py):
    def run(self):
        build = ROOT / "build" / "pip"
        jobs = str(os.cpu_count() or 2)
        env = dict(os.environ)
        if shutil.which("ccache"):
            env.setdefault("CMAKE_CXX_COMPILER_LAUNCHER", "ccache")
            env.setdefault("CCACHE_BASEDIR", str(ROOT))
        subprocess.run(
            ["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
             "-DCMAKE_CXX_FLAGS=-Wall -Wextra", "-DIDENTUNE_BUILD_TESTS=OFF",
             "-DIDENTUNE_BUILD_BENCH=OFF", "-DIDENTUNE_BUILD_PYTHON=ON",
             f"-DPython_EXECUTABLE={sys.executable}"],
            check=True, env=env, stdout=subprocess.DEVNULL)
        subprocess.run(["cmake", "--build", str(build), "--target", "identune_python_package",
                        "-j", jobs], check=True, env=env)
        target = Path(self.build_lib) / "identune"
        if target.exists():
            shutil.rmtree(target)
        shutil.copytree(build / "python" / "identune", target)


class BinaryDistribution(Distribution):
    """The wheel holds a compiled module: tagged for this platform and Python."""

    def has_ext_modules(self):
        return True


setup(version=project_version(), cmdclass={"build_py": CMakeBuildPy},
      distclass=BinaryDistribution, options={"build": {"build_base": "build/setuptools"}})
