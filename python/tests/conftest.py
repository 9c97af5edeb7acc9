"""Shared fixtures of the Python tests: closed surfaces made with numpy,
and the vtm CLI (VTM_BIN, or build/vtm next to the checkout) to compare with."""

import os
import pathlib

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def icosphere(levels, radius=1.0):
    """A sphere: an icosahedron subdivided `levels` times, projected."""
    t = (1 + 5**0.5) / 2
    V = np.array(
        [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
         [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], float)
    F = np.array(
        [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
         [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
         [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]])
    for _ in range(levels):
        points, midpoint, faces = list(V), {}, []

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in midpoint:
                points.append((V[a] + V[b]) / 2)
                midpoint[key] = len(points) - 1
            return midpoint[key]

        for a, b, c in F:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            faces += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        V, F = np.array(points), np.array(faces)
    return radius * V / np.linalg.norm(V, axis=1)[:, None], F


def torus(R=1.0, r=0.4, nu=48, nv=16):
    """A torus around z, outward triangles, from a (nu, nv) grid."""
    u = 2 * np.pi * np.arange(nu) / nu
    v = 2 * np.pi * np.arange(nv) / nv
    uu, vv = np.meshgrid(u, v, indexing="ij")
    V = np.stack([(R + r * np.cos(vv)) * np.cos(uu), (R + r * np.cos(vv)) * np.sin(uu),
                  r * np.sin(vv)], axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    a = i * nv + j
    b = ((i + 1) % nu) * nv + j
    c = ((i + 1) % nu) * nv + (j + 1) % nv
    d = i * nv + (j + 1) % nv
    F = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                        np.stack([a, c, d], -1).reshape(-1, 3)])
    return V, F


def write_off(path, V, F):
    with open(path, "w") as f:
        f.write("OFF\n%d %d 0\n" % (len(V), len(F)))
        for p in V:
            f.write("%.17g %.17g %.17g\n" % tuple(p))
        for t in F:
            f.write("3 %d %d %d\n" % tuple(t))


@pytest.fixture(scope="session")
def vtm_cli():
    path = pathlib.Path(os.environ.get("VTM_BIN", ROOT / "build" / "vtm"))
    if not path.exists():
        pytest.skip("the vtm CLI is not built (%s)" % path)
    return str(path)
