"""Meshing from numpy arrays: counts, orientation, quality, determinism,
and the same arrays as the vtm CLI for the same surface and seed."""

import subprocess

import numpy as np
import pytest

import vtm
from conftest import icosphere, torus, write_off


def signed_volumes(points, tets):
    a, b, c, d = (points[tets[:, k]] for k in range(4))
    return np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a) / 6


@pytest.mark.parametrize("shape,n", [("sphere", 1500), ("torus", 2000)])
def test_mesh_from_numpy(shape, n):
    V, F = icosphere(3) if shape == "sphere" else torus()
    points, tets, triangles, info = vtm.tetrahedralize(V, F, vertices=n, info=True)
    assert points.shape[1] == 3 and points.dtype == np.float64
    assert tets.shape[1] == 4 and tets.dtype == np.int64
    assert triangles.shape[1] == 3
    assert abs(len(points) - n) <= 0.01 * n
    assert tets.min() >= 0 and tets.max() < len(points)
    assert (signed_volumes(points, tets) > 0).all()
    q = vtm.quality(points, tets, triangles, surface=(V, F))
    assert q["valid"], q["problems"]
    assert q["radius_ratio_min"] > 0.25 and q["radius_ratio_mean"] > 0.85
    # vtm orients the shells itself: the enclosed volume up to its sign.
    exact = abs(signed_volumes(np.vstack([V, [[0, 0, 0]]]),
                               np.hstack([F, np.full((len(F), 1), len(V))])).sum())
    assert abs(q["volume"] - exact) < 0.02 * exact
    assert info["iterations"] > 0 and "optimise" in info["seconds"]


def test_same_arrays_as_the_cli(tmp_path, vtm_cli):
    V, F = torus(nu=40, nv=14)
    write_off(tmp_path / "torus.off", V, F)
    out = tmp_path / "torus.mesh"
    subprocess.run([vtm_cli, "mesh", str(tmp_path / "torus.off"), "-n", "800", "--seed", "3",
                    "-q", "-o", str(out)], check=True)
    cli_points, cli_tets, cli_triangles = vtm.read(out, triangles=True)
    points, tets, triangles = vtm.tetrahedralize(V, F, vertices=800, seed=3)
    assert np.array_equal(points, cli_points)  # bit for bit: %.17g reads back exactly
    assert np.array_equal(tets, cli_tets)
    assert np.array_equal(triangles, cli_triangles)


def test_deterministic_on_any_thread_count_and_seeded():
    V, F = icosphere(2)
    one = vtm.tetrahedralize(V, F, vertices=600, threads=1)
    two = vtm.tetrahedralize(V, F, vertices=600, threads=2)
    three = vtm.tetrahedralize(V, F, vertices=600, threads=3)
    for a, b, c in zip(one, two, three):
        assert np.array_equal(a, b) and np.array_equal(a, c)
    other = vtm.tetrahedralize(V, F, vertices=600, threads=2, seed=9)
    assert not np.array_equal(one[0], other[0])


def test_arrays_of_any_layout_and_integer_type():
    V, F = icosphere(2)
    ref = vtm.tetrahedralize(V, F, vertices=300)
    Vf = np.asfortranarray(V)
    F32 = F.astype(np.int32)
    wide = np.zeros((len(V), 6))
    wide[:, ::2] = V  # a strided view
    for v, f in [(Vf, F32), (wide[:, ::2], F.astype(np.uint64)), (V.tolist(), F.tolist())]:
        got = vtm.tetrahedralize(v, f, vertices=300)
        assert all(np.array_equal(a, b) for a, b in zip(ref, got))


def test_options_reach_the_mesher():
    V, F = icosphere(2)
    _, _, _, info = vtm.tetrahedralize(V, F, vertices=400, iterations=3, info=True,
                                       refinement="never", improvement=False)
    assert info["iterations"] <= 3 and not info["refinement"]
    assert "improve" not in info["seconds"]
    sized = vtm.tetrahedralize(V, F, vertices=400, sizing=lambda x, y, z: 1.0 + (x > 0))
    assert abs(len(sized[0]) - 400) <= 4
    # Coarser where x > 0: fewer vertices on that side.
    assert (sized[0][:, 0] > 0).sum() < (sized[0][:, 0] < 0).sum()
