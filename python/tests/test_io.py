"""Files: every format vtm writes reads back (with vtm and with meshio),
surfaces read from files, mesh_file."""

import numpy as np
import pytest

import vtm
from conftest import icosphere, write_off


@pytest.fixture(scope="module")
def sphere_mesh():
    V, F = icosphere(2)
    return vtm.tetrahedralize(V, F, vertices=400)


def labelled_rows(cells, refs):
    """The cells with their refs as a sorted set of rows (Gmsh files group
    the cells by ref, so the order may change)."""
    return sorted(map(tuple, np.hstack([cells, np.asarray(refs).reshape(-1, 1)])))


@pytest.mark.parametrize("ext", [".mesh", ".vtk", ".msh", ".ele", ".node"])
def test_write_read_round_trip(tmp_path, sphere_mesh, ext):
    points, tets, triangles = sphere_mesh
    refs = np.arange(len(tets)) % 3 + 1
    vtm.write(tmp_path / ("m" + ext), points, tets, triangles, tet_refs=refs)
    p, t, tr, tet_refs, _ = vtm.read(tmp_path / ("m" + ext), triangles=True, refs=True)
    assert np.array_equal(p, points)  # bit for bit
    if ext == ".vtk":  # the tets only, with their refs (cell data region)
        assert np.array_equal(t, tets) and len(tr) == 0
        assert np.array_equal(tet_refs, refs)
        return
    assert labelled_rows(t, tet_refs) == labelled_rows(tets, refs)
    assert len(tr) == len(triangles)


def test_msh22_and_vtu(tmp_path, sphere_mesh):
    points, tets, triangles = sphere_mesh
    vtm.write(tmp_path / "m.msh", points, tets, triangles, msh22=True)
    assert open(tmp_path / "m.msh").read().startswith("$MeshFormat\n2.2")
    vtm.write(tmp_path / "m.vtu", points, tets)
    assert "UnstructuredGrid" in open(tmp_path / "m.vtu").read()


def test_meshio_reads_what_vtm_writes_and_back(tmp_path, sphere_mesh):
    meshio = pytest.importorskip("meshio")
    points, tets, triangles = sphere_mesh
    for ext in (".vtu", ".msh", ".mesh"):
        vtm.write(tmp_path / ("m" + ext), points, tets, triangles)
        m = meshio.read(tmp_path / ("m" + ext))
        assert np.array_equal(m.points, points)
        assert np.array_equal(m.cells_dict["tetra"], tets)
    # meshio's own Gmsh file read by vtm.
    meshio.write(tmp_path / "theirs.msh", meshio.Mesh(points, [("tetra", tets)]),
                 file_format="gmsh22", binary=False)
    p, t = vtm.read(tmp_path / "theirs.msh")
    assert np.array_equal(p, points) and np.array_equal(t, tets)


def test_read_surface_and_mesh_file(tmp_path):
    V, F = icosphere(2)
    write_off(tmp_path / "s.off", V, F)
    V2, F2 = vtm.read_surface(tmp_path / "s.off")
    assert np.array_equal(V2, V) and np.array_equal(F2, F)
    mesh, info = vtm.mesh_file(tmp_path / "s.off", vertices=300, info=True)
    ref = vtm.tetrahedralize(V, F, vertices=300)
    try:
        import meshio  # noqa: F401
        points, tets = mesh.points, mesh.cells_dict["tetra"]
    except ImportError:
        points, tets = mesh["points"], mesh["tets"]
    assert np.array_equal(points, ref[0]) and np.array_equal(tets, ref[1])
    assert info["iterations"] > 0


def test_file_errors(tmp_path, sphere_mesh):
    points, tets, _ = sphere_mesh
    with pytest.raises(vtm.Error) as e:
        vtm.read_surface(tmp_path / "missing.off")
    assert e.value.code == 66
    (tmp_path / "bad.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n")
    with pytest.raises(vtm.Error) as e:
        vtm.read_surface(tmp_path / "bad.off")
    assert e.value.code == 65 and "bad.off" in str(e.value)
    with pytest.raises(vtm.Error) as e:
        vtm.write(tmp_path / "m.xyz", points, tets)
    assert e.value.code == 64
    with pytest.raises(vtm.Error) as e:
        vtm.write(tmp_path / "no" / "such" / "dir.mesh", points, tets)
    assert e.value.code == 73
