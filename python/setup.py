"""Builds the Python module vtm: the engine (vtm.cpp, delaunay/*.cpp, as the
drop-in compile line has them) and the pybind11 binding (src/), into one
extension, vtm._vtm. Offline, with Debian's setuptools and pybind11-dev:

    pip install --no-build-isolation ./python

Needs the checkout around this folder (the engine's sources are in ..).
"""

import glob
import os
import subprocess

from setuptools import Extension, setup

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def relative(paths):
    return sorted(os.path.relpath(p, HERE) for p in paths)


def eigen_include():
    try:
        flags = subprocess.run(["pkg-config", "--cflags-only-I", "eigen3"], capture_output=True,
                               text=True, check=True).stdout.split()
        return [f[2:] for f in flags]
    except (OSError, subprocess.CalledProcessError):
        return ["/usr/include/eigen3"]


def version():
    with open(os.path.join(ROOT, "CMakeLists.txt")) as f:
        for line in f:
            if line.startswith("project(vtm VERSION"):
                return line.split()[2]
    return "0.0.0"


os.chdir(HERE)  # sources are relative to this folder, as setuptools wants
sources = relative(glob.glob(os.path.join(HERE, "src", "*.cpp")) +
                   [os.path.join(ROOT, "vtm.cpp")] +
                   glob.glob(os.path.join(ROOT, "delaunay", "*.cpp")))

setup(
    name="vtm",
    version=version(),
    description="Variational Tetrahedral Meshing: isotropic tet meshes of closed surfaces",
    packages=["vtm"],
    python_requires=">=3.8",
    install_requires=["numpy"],
    ext_modules=[
        Extension(
            "vtm._vtm",
            sources=sources,
            include_dirs=[ROOT, "/usr/include/pybind11"] + eigen_include(),
            language="c++",
            # The exact predicates need IEEE double evaluation.
            extra_compile_args=["-std=c++17", "-O2", "-ffp-contract=off", "-fno-fast-math",
                                "-fvisibility=hidden"],
            extra_link_args=["-pthread"],
        )
    ],
    zip_safe=False,
)
