#!/usr/bin/env python3
"""Meshing through the Python module against the CLI, whole processes, in
one run: the same surface file, budget and seed, output written by both.

    PYTHONPATH=build/python bench/bench_python.py [--model FILE] [-n N] [--repeat R]

Defaults: bunny00.off from CGAL's demo data (build/cgal-data/data/meshes),
N = 49000, K = 1, 3 repeats, alternating CLI and Python; prints the medians
and their ratio, and checks that both wrote the same mesh (the same points,
tets and triangles; the CLI also writes vtm's region refs, all 1).
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

PYTHON_RUN = """
import sys, vtm
V, F = vtm.read_surface(sys.argv[1])
points, tets, triangles = vtm.tetrahedralize(V, F, vertices=int(sys.argv[2]))
vtm.write(sys.argv[3], points, tets, triangles)
"""


def timed(command, env=None):
    start = time.perf_counter()
    subprocess.run(command, check=True, env=env, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def same_mesh(a, b):
    sys.path.insert(0, os.path.join(ROOT, "build/python"))
    import numpy as np
    import vtm

    return all(np.array_equal(x, y) for x, y in zip(vtm.read(a, triangles=True),
                                                     vtm.read(b, triangles=True)))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default=os.path.join(ROOT, "build/cgal-data/data/meshes/bunny00.off"))
    parser.add_argument("-n", type=int, default=49000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--vtm", default=os.path.join(ROOT, "build/vtm"))
    args = parser.parse_args()
    if not os.path.exists(args.model):
        sys.exit("bench_python: no model %s (make sweep extracts CGAL's demo data)" % args.model)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.join(ROOT, "build/python") + os.pathsep + env.get("PYTHONPATH", "")
    with tempfile.TemporaryDirectory() as tmp:
        cli_out, py_out = os.path.join(tmp, "cli.mesh"), os.path.join(tmp, "py.mesh")
        cli, py = [], []
        for _ in range(args.repeat):
            cli.append(timed([args.vtm, "mesh", args.model, "-n", str(args.n), "-q", "-o", cli_out]))
            py.append(timed([sys.executable, "-c", PYTHON_RUN, args.model, str(args.n), py_out], env))
        same = same_mesh(cli_out, py_out)
    c, p = statistics.median(cli), statistics.median(py)
    name = os.path.basename(args.model)
    print("%-14s %8s %12s %12s %14s %10s" % ("model", "vertices", "CLI s", "Python s",
                                             "Python / CLI", "same mesh"))
    print("%-14s %8d %12.2f %12.2f %14.3f %10s" % (name, args.n, c, p, p / c, "yes" if same else "NO"))
    print("runs: CLI %s, Python %s" % (" ".join("%.2f" % t for t in cli),
                                       " ".join("%.2f" % t for t in py)))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
