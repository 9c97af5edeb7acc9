"""Several materials in one mesh (issue 16): vtm.mesh on a list of (V, F)
surfaces returns the tet labels; a list of one surface is tetrahedralize;
crossing surfaces are refused (vtm.Error, code 65)."""

import subprocess

import numpy as np
import pytest

import vtm
from conftest import icosphere, write_off


def block(lo, hi, n=4):
    """The box [lo / n, hi / n] (lattice units), each face split into unit
    squares of two triangles along the diagonal from the lowest corner to the
    highest, outward: boxes sharing a face share its triangles exactly."""
    index, V, F = {}, [], []

    def vertex(q):
        q = tuple(q)
        if q not in index:
            index[q] = len(V)
            V.append([c / n for c in q])
        return index[q]

    for a in range(3):
        u, w = (a + 1) % 3, (a + 2) % 3
        for side, plane in ((0, lo[a]), (1, hi[a])):
            for i in range(lo[u], hi[u]):
                for j in range(lo[w], hi[w]):
                    def at(di, dj):
                        q = [0, 0, 0]
                        q[a], q[u], q[w] = plane, i + di, j + dj
                        return vertex(q)
                    p00, p10, p11, p01 = at(0, 0), at(1, 0), at(1, 1), at(0, 1)
                    if side:
                        F += [[p00, p10, p11], [p00, p11, p01]]
                    else:
                        F += [[p00, p11, p10], [p00, p01, p11]]
    return np.array(V, float), np.array(F)


def two_boxes():
    return [block((0, 0, 0), (4, 4, 4)), block((4, 0, 0), (8, 4, 4))]


def label_volumes(points, tets, labels):
    a, b, c, d = (points[tets[:, k]] for k in range(4))
    vol = np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a) / 6
    return {int(l): vol[labels == l].sum() for l in np.unique(labels)}


def test_two_boxes_two_labels():
    points, tets, triangles, labels, refs, info = vtm.mesh(
        two_boxes(), vertices=600, gradation=0, iterations=12, triangle_refs=True, info=True)
    assert labels.dtype == np.int32 and labels.shape == (len(tets),)
    assert refs.dtype == np.int32 and refs.shape == (len(triangles),)
    volumes = label_volumes(points, tets, labels)
    assert sorted(volumes) == [1, 2]
    for label in (1, 2):
        assert volumes[label] == pytest.approx(1.0, rel=0.02)
    # Label 1 is the first surface of the list: the box x < 1.
    a, b, c, d = (points[tets[:, k]] for k in range(4))
    x = (a + b + c + d)[:, 0] / 4
    assert x[labels == 1].mean() < 1 < x[labels == 2].mean()
    assert set(refs.tolist()) == {1, 2, 1002}
    assert [m["label"] for m in info["materials"]] == [1, 2]
    for m in info["materials"]:
        assert m["input_volume"] == pytest.approx(1.0)
    assert "optimise" in info["seconds"]
    # The plain form: four arrays.
    plain = vtm.mesh(two_boxes(), vertices=600, gradation=0, iterations=12)
    assert len(plain) == 4
    for x, y in zip(plain, (points, tets, triangles, labels)):
        assert np.array_equal(x, y)


def test_a_list_of_one_surface_is_tetrahedralize():
    V, F = icosphere(2)
    single = vtm.tetrahedralize(V, F, vertices=300, seed=2)
    points, tets, triangles, labels = vtm.mesh([(V, F)], vertices=300, seed=2)
    for a, b in zip(single, (points, tets, triangles)):
        assert np.array_equal(a, b)
    assert labels.dtype == np.int32 and (labels == 1).all() and len(labels) == len(tets)
    # Lists, tuples and integer types as tetrahedralize takes them.
    again = vtm.mesh(((V.tolist(), F.astype(np.int32)),), voids=[], vertices=300, seed=2)
    assert all(np.array_equal(a, b) for a, b in zip(again, (points, tets, triangles, labels)))


def test_crossing_surfaces_are_refused():
    V, F = icosphere(2)
    with pytest.raises(vtm.Error) as e:
        vtm.mesh([(V, F), (V + [0.8, 0, 0], F)], vertices=300)
    assert e.value.code == 65


def test_a_void():
    V, F = icosphere(3, radius=0.3)
    points, tets, _, labels = vtm.mesh(two_boxes(), voids=[(V + 0.5, F)], vertices=800,
                                       gradation=0, iterations=12)
    volumes = label_volumes(points, tets, labels)
    ball = 4 * np.pi / 3 * 0.3**3
    assert volumes[1] == pytest.approx(1 - ball, rel=0.03)
    assert volumes[2] == pytest.approx(1.0, rel=0.02)
    centroids = sum(points[tets[:, k]] for k in range(4)) / 4
    assert np.linalg.norm(centroids - 0.5, axis=1).min() > 0.2


def test_bad_lists():
    V, F = icosphere(1)
    with pytest.raises(TypeError, match="materials must be a list of"):
        vtm.mesh(V)
    with pytest.raises(TypeError, match=r"materials\[1\] must be a \(V, F\) pair"):
        vtm.mesh([(V, F), V])
    with pytest.raises(TypeError, match=r"voids\[0\] must be a \(V, F\) pair"):
        vtm.mesh([(V, F)], voids=[3])
    with pytest.raises(ValueError, match=r"materials\[1\] V must be an \(n, 3\) array"):
        vtm.mesh([(V, F), (V[:, :2], F)])
    with pytest.raises(ValueError, match=r"materials\[0\] F\[0, 0\] = -1 is out of range"):
        vtm.mesh([(V, np.vstack([[-1, 0, 1], F]))])
    with pytest.raises(ValueError, match="at least one"):
        vtm.mesh([])
    with pytest.raises(TypeError, match="unexpected keyword argument 'bogus'"):
        vtm.mesh([(V, F)], bogus=1)


def test_signature_and_doc():
    import inspect
    sig = inspect.signature(vtm.mesh)
    assert list(sig.parameters)[:4] == ["materials", "voids", "info", "triangle_refs"]
    assert sig.parameters["voids"].default is None
    assert sig.parameters["vertices"].default == 1000
    for word in ("labels", "int32", "voids", "1000 i + j", "vtm.Error"):
        assert word in vtm.mesh.__doc__


def test_labels_written_and_same_as_the_cli(tmp_path, vtm_cli):
    boxes = two_boxes()
    for name, (V, F) in zip(("a.off", "b.off"), boxes):
        write_off(tmp_path / name, V, F)
    out = tmp_path / "cli.mesh"
    subprocess.run([vtm_cli, "mesh", str(tmp_path / "a.off"), str(tmp_path / "b.off"), "-n",
                    "500", "-k", "0", "--iterations", "10", "-q", "-o", str(out)], check=True)
    points, tets, triangles, labels, refs = vtm.mesh(boxes, vertices=500, gradation=0,
                                                     iterations=10, triangle_refs=True)
    cli = vtm.read(out, triangles=True, refs=True)
    for a, b in zip(cli, (points, tets, triangles, labels, refs)):
        assert np.array_equal(a, b)
    vtm.write(tmp_path / "py.mesh", points, tets, triangles, tet_refs=labels, triangle_refs=refs)
    assert (tmp_path / "py.mesh").read_bytes() == out.read_bytes()


def test_material_sizes():
    # Both boxes sized: the count follows from the sizes; tets per volume as 1 / H^3.
    points, tets, triangles, labels = vtm.mesh(
        two_boxes(), vertices=100, iterations=12, material_edge_lengths=[0.2, 0.14])
    counts = {l: int((labels == l).sum()) for l in (1, 2)}
    assert counts[2] / counts[1] == pytest.approx((0.2 / 0.14) ** 3, rel=0.2)
    with pytest.raises(vtm.Error):
        vtm.mesh(two_boxes(), vertices=300, material_edge_lengths=[0, 0.02])
    with pytest.raises(TypeError):
        vtm.mesh(two_boxes(), material_edge_lengths="0.1")
