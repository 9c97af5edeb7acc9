"""repair=True (issue 17): an icosphere with a few triangles missing and a
second one overlapping it are refused as they are, with a hint, and meshed
with repair=True as the solid their winding number defines."""

import numpy as np
import pytest

import vtm
from conftest import icosphere


def open_sphere():
    V, F = icosphere(3)
    return V, F[:-3]  # three triangles missing: holes


def test_without_repair_the_refusal_names_the_option():
    V, F = open_sphere()
    with pytest.raises(vtm.Error) as e:
        vtm.tetrahedralize(V, F, vertices=400)
    assert e.value.code == 65 and "--repair" in str(e.value)


def test_holes_are_closed_over():
    V, F = open_sphere()
    points, tets, _ = vtm.tetrahedralize(V, F, vertices=800, repair=True)
    assert abs(len(points) - 800) <= 8
    q = vtm.quality(points, tets)
    assert q["valid"] and q["radius_ratio_min"] >= 0.25
    # The polyhedron of the closed icosphere, which the mesh fits.
    _, Fc = icosphere(3)
    a, b, c = V[Fc[:, 0]], V[Fc[:, 1]], V[Fc[:, 2]]
    closed = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6
    assert q["volume"] == pytest.approx(closed, rel=0.02)


def test_overlapping_spheres_give_their_union():
    V, F = icosphere(3)
    V2 = np.concatenate([V, V + [1.2, 0, 0]])
    F2 = np.concatenate([F, F + len(V)])
    points, tets, _, info = vtm.tetrahedralize(V2, F2, vertices=800, repair=True, info=True)
    assert any("refused as it is (self-intersection" in r for r in info["repairs"])
    d = 1.2  # two unit balls d apart, less their lens
    union = 2 * 4 * np.pi / 3 - np.pi * (4 + d) * (2 - d) ** 2 / 12
    assert vtm.quality(points, tets)["volume"] == pytest.approx(union, rel=0.03)
