#!/usr/bin/python3
"""Writes the seed corpus of the fuzz targets (tests/fuzz/corpus/TARGET/):
a few small valid and nearly valid files per reader, written here, by
meshio (an independent writer) and by vtm itself (its CLI, argument 1).

  tests/fuzz/make_corpus.py build/vtm

The corpus is committed; rerun this only to change it."""
import os
import shutil
import struct
import subprocess
import sys
import tempfile

import meshio
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "corpus")

# A tetrahedron and a unit cube (8 corners; 12 outward triangles; 6 tets).
TET_P = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
TET_F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
CUBE_P = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
CUBE_F = [(0, 2, 3), (0, 3, 1), (4, 5, 7), (4, 7, 6), (0, 1, 5), (0, 5, 4),
          (2, 6, 7), (2, 7, 3), (0, 4, 6), (0, 6, 2), (1, 3, 7), (1, 7, 5)]
CUBE_T = [(0, 1, 3, 7), (0, 3, 2, 7), (0, 2, 6, 7), (0, 6, 4, 7), (0, 4, 5, 7), (0, 5, 1, 7)]


def put(target, name, data):
    os.makedirs(os.path.join(OUT, target), exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(os.path.join(OUT, target, name), mode) as f:
        f.write(data)


def off(points, faces):
    s = "OFF\n%d %d 0\n" % (len(points), len(faces))
    s += "".join("%g %g %g\n" % p for p in points)
    return s + "".join("3 %d %d %d\n" % f for f in faces)


def surfaces():
    put("off", "tet.off", off(TET_P, TET_F))
    put("off", "cube.off", "# a cube\n" + off(CUBE_P, CUBE_F))
    put("off", "quads.off", "COFF\n4 1 0\n0 0 0 1 0 0 1\n1 0 0 1 0 0 1\n1 1 0 1 0 0 1\n"
        "0 1 0 1 0 0 1\n4 0 1 2 3\n")
    put("off", "bad_index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    obj = "".join("v %g %g %g\n" % p for p in TET_P)
    put("obj", "tet.obj", obj + "".join("f %d %d %d\n" % tuple(i + 1 for i in f) for f in TET_F))
    put("obj", "slashes.obj", "# vt vn\n" + obj + "vt 0 0\nvn 0 0 1\n"
        "f 1/1/1 3/1/1 2/1/1\nf -4//1 -3//1 -1//1\nf 1 4 \\\n 3\nf 2 3 4\n")
    put("obj", "bad.obj", obj + "f 1 2\n")
    stl = "solid tet\n"
    for f in TET_F:
        stl += " facet normal 0 0 0\n  outer loop\n"
        stl += "".join("   vertex %g %g %g\n" % TET_P[i] for i in f)
        stl += "  endloop\n endfacet\n"
    put("stl_ascii", "tet.stl", stl + "endsolid tet\n")
    put("stl_ascii", "truncated.stl", stl[:120])
    for first in (b"b", b"c"):  # even and odd first byte (see fuzz_readers.cpp)
        data = first + bytes(79) + struct.pack("<I", len(TET_F))
        for f in TET_F:
            data += struct.pack("<3f", 0, 0, 0)
            for i in f:
                data += struct.pack("<3f", *TET_P[i])
            data += b"\0\0"
        put("stl_binary", "tet_%s.stl" % first.decode(), data)
    put("stl_binary", "short_count.stl", bytes(80) + struct.pack("<I", 9) + bytes(50))
    head = "ply\nformat %s 1.0\ncomment tet\nelement vertex 4\nproperty float x\n" \
           "property float y\nproperty float z\nelement face 4\n" \
           "property list uchar int vertex_indices\nend_header\n"
    put("ply_ascii", "tet.ply", head % "ascii" + "".join("%g %g %g\n" % p for p in TET_P) +
        "".join("3 %d %d %d\n" % f for f in TET_F))
    put("ply_ascii", "extra.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\n"
        "property double y\nproperty double z\nproperty uchar red\nelement face 4\n"
        "property list uint8 uint32 vertex_index\nproperty int flags\nend_header\n" +
        "".join("%g %g %g 7\n" % p for p in TET_P) + "".join("3 %d %d %d 0\n" % f for f in TET_F))
    for target, fmt, e in (("ply_binary_le", "binary_little_endian", "<"),
                           ("ply_binary_be", "binary_big_endian", ">")):
        body = b"".join(struct.pack(e + "3f", *p) for p in TET_P)
        body += b"".join(struct.pack(e + "B3i", 3, *f) for f in TET_F)
        put(target, "tet.ply", (head % fmt).encode() + body)
        put(target, "truncated.ply", (head % fmt).encode() + body[:30])


def meshes(vtm):
    pts = np.array(CUBE_P, dtype=float)
    cells = [("triangle", np.array(CUBE_F)), ("tetra", np.array(CUBE_T))]
    refs = [np.arange(12) % 2 + 1, np.full(6, 3)]
    m = meshio.Mesh(pts, cells, cell_data={"gmsh:physical": refs, "gmsh:geometrical": refs,
                                             "medit:ref": refs})
    tmp = tempfile.mkdtemp()
    try:
        for target, ext, kw in (("medit", ".mesh", {}), ("vtk", ".vtk", {"binary": False}),
                                ("vtu", ".vtu", {"binary": False}),
                                ("msh22", ".msh", {"file_format": "gmsh22", "binary": False}),
                                ("msh41", ".msh", {"file_format": "gmsh", "binary": False})):
            path = os.path.join(tmp, "meshio" + ext)
            # meshio's MSH 4.1 writer wants entity tags for mixed cells: tets only.
            tets = meshio.Mesh(pts, [("tetra", np.array(CUBE_T))],
                               cell_data={"gmsh:physical": [refs[1]],
                                          "gmsh:geometrical": [refs[1]]})
            meshio.write(path, tets if target == "msh41" else m, **kw)
            put(target, "meshio" + ext, open(path).read())
        # vtm's own files: the Delaunay of the cube's corners.
        xyz = os.path.join(tmp, "cube.xyz")
        open(xyz, "w").write("".join("%g %g %g\n" % p for p in CUBE_P))
        for target, ext in (("medit", ".mesh"), ("vtk", ".vtk"), ("vtu", ".vtu"),
                            ("msh41", ".msh"), ("tetgen", ".ele")):
            out = os.path.join(tmp, "vtm" + ext)
            subprocess.run([vtm, "delaunay", "-q", xyz, "-o", out], check=True)
            if target == "tetgen":
                parts = [open(os.path.join(tmp, "vtm" + e)).read() for e in (".node", ".ele")]
                face = "12 1\n" + "".join("%d %d %d %d %d\n" % (i + 1, *(v + 1 for v in f), 1)
                                          for i, f in enumerate(CUBE_F))
                put(target, "vtm", "\0".join(parts + [face]))
                put(target, "no_face", "\0".join(parts))
            else:
                put(target, "vtm" + ext, open(out).read())
    finally:
        shutil.rmtree(tmp)
    put("medit", "bad.mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n2\n0 0 0 0\n1 0 0 0\n"
        "Tetrahedra\n1\n1 2 3 4 0\nEnd\n")
    put("vtk", "offsets.vtk", "# vtk DataFile Version 5.1\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n"
        "POINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 2 4\nOFFSETS vtktypeint64\n0 4\n"
        "CONNECTIVITY vtktypeint64\n0 1 2 3\nCELL_TYPES 1\n10\n")
    put("vtu", "bad_offsets.vtu", "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid>"
        "<Piece NumberOfPoints=\"4\" NumberOfCells=\"1\"><Points><DataArray type=\"Float64\" "
        "NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 0 1 0 0 0 1</DataArray></Points>"
        "<Cells><DataArray Name=\"connectivity\">0 1 2 3</DataArray><DataArray Name=\"offsets\">"
        "3</DataArray><DataArray Name=\"types\">10</DataArray></Cells></Piece></UnstructuredGrid>"
        "</VTKFile>\n")
    put("msh22", "bad_node.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n1\n1 0 0 0\n"
        "$EndNodes\n$Elements\n1\n1 4 2 0 1 1 2 3 4\n$EndElements\n")
    put("tetgen", "bad_index", "4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n\0"
        "1 4 0\n1 1 2 3 5\n")


def points():
    put("points", "cube.xyz", "".join("%g %g %g\n" % p for p in CUBE_P))
    put("points", "comments.xyz", "# corners\n0 0 0\n\n1e0 0 0 # x\n0 1 0\r\n0 0 1\n")
    put("points", "bad.xyz", "0 0 0\n1 0\n")
    put("points_node", "tet.node", "4 3 1 1\n1 0 0 0 5 1\n2 1 0 0 5 1\n3 0 1 0 5 0\n4 0 0 1 5 0\n")
    put("points_node", "zero_based.node", "# 0-based\n2 3\n0 0 0 0\n1 1 1 1\n")


def pipeline():
    # See fuzz_pipeline.cpp: flags, n, 3 n coordinate bytes (/ 16), triangles.
    def encode(flags, pts, faces, scale=16):
        n = len(pts)
        data = bytes([flags, n - 4])
        data += bytes(int(c * scale) & 255 for p in pts for c in p)
        return data + bytes(i for f in faces for i in f)
    put("pipeline", "tet", encode(0, TET_P, TET_F, 32))
    put("pipeline", "cube", encode(1, CUBE_P, CUBE_F, 32))
    put("pipeline", "cube_no_features", encode(6, CUBE_P, CUBE_F, 48))
    octa_p = [(2, 1, 1), (0, 1, 1), (1, 2, 1), (1, 0, 1), (1, 1, 2), (1, 1, 0)]
    octa_f = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]
    put("pipeline", "octahedron", encode(0, octa_p, octa_f, 64))
    # A cube with a cubic void: the inner shell reversed.
    inner = [tuple(1 + c for c in p) for p in CUBE_P]
    outer = [tuple(3 * c for c in p) for p in CUBE_P]
    faces = CUBE_F + [(a + 8, c + 8, b + 8) for a, b, c in CUBE_F]
    put("pipeline", "void", encode(0, outer + inner, faces, 16))


if __name__ == "__main__":
    surfaces()
    meshes(sys.argv[1])
    points()
    pipeline()
