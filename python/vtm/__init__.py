"""vtm: Variational Tetrahedral Meshing (Alliez et al., SIGGRAPH 2005).

Meshes the inside of a closed triangle surface with nearly regular
tetrahedra, at a prescribed number of vertices::

    import vtm
    V, F = vtm.read_surface("part.stl")
    points, tets, triangles = vtm.tetrahedralize(V, F, vertices=20000, seed=1)
    vtm.write("part.vtu", points, tets, triangles)
    print(vtm.quality(points, tets, surface=(V, F))["radius_ratio_min"])

Arrays are numpy arrays: points (n, 3) float64, tets (m, 4) and triangles
(k, 3) int64, 0-based. Tets are positively oriented, boundary triangles
face outward. Bad arrays raise ValueError; what vtm refuses (an open or
self-intersecting surface, a bad option, an unreadable file) raises
vtm.Error, whose .code is the exit code the vtm CLI would return.

Several materials in one mesh, one closed surface each (labels 1, 2, ...)::

    points, tets, triangles, labels = vtm.mesh([(V1, F1), (V2, F2)], vertices=20000)
    vtm.write("parts.mesh", points, tets, tet_refs=labels)
"""

import inspect as _inspect

from . import _vtm

Error = _vtm.Error
__version__ = _vtm.version()

__all__ = [
    "Error",
    "default_options",
    "mesh",
    "mesh_file",
    "quality",
    "read",
    "read_surface",
    "tetrahedralize",
    "version",
    "write",
]


def version():
    """The library version, "MAJOR.MINOR.PATCH"."""
    return _vtm.version()


def default_options():
    """Every option of tetrahedralize and mesh_file with its default, as a
    dict (the defaults of vtm::Options in C++)."""
    return _vtm.default_options()


def _options_text():
    defaults = _vtm.default_options()
    rows = []
    for name, doc in _vtm.option_docs():
        rows.append("    %s=%r\n        %s" % (name, defaults[name], doc))
    return "\n".join(rows)


def _with_options(function, leading, keywords=()):
    """Gives function (leading positional parameters, then **options) the
    signature of every option as a keyword with its default, and lists the
    options in its docstring. leading: names, or (name, default) pairs;
    keywords: (name, default) pairs of its own keyword-only parameters,
    after info."""
    params = []
    for p in leading:
        name, default = p if isinstance(p, tuple) else (p, _inspect.Parameter.empty)
        params.append(_inspect.Parameter(name, _inspect.Parameter.POSITIONAL_OR_KEYWORD,
                                         default=default))
    params.append(_inspect.Parameter("info", _inspect.Parameter.KEYWORD_ONLY, default=False))
    for name, value in keywords:
        params.append(_inspect.Parameter(name, _inspect.Parameter.KEYWORD_ONLY, default=value))
    for name, value in _vtm.default_options().items():
        params.append(_inspect.Parameter(name, _inspect.Parameter.KEYWORD_ONLY, default=value))
    function.__signature__ = _inspect.Signature(params)
    function.__doc__ += "\n    Options (keywords, the defaults of vtm::Options):\n" + _options_text()
    return function


def tetrahedralize(V, F, *, info=False, **options):
    """Meshes the domain bounded by a closed triangle surface.

    Inputs:
        V   (n, 3) real array: the surface's vertex positions
        F   (k, 3) integer array: its triangles, 0-based indices into V;
            closed, manifold, not self-intersecting (any genus, several
            components, nested shells for voids)
        info  also return the figures of the run as a dict
    Outputs:
        points     (N, 3) float64: the mesh vertices (N within 1% of the
                   budget `vertices`)
        tets       (M, 4) int64: positively oriented tetrahedra
        triangles  (B, 3) int64: the boundary triangles, outward
        info       (when info=True) dict: crease_edges, iterations,
                   seconds (per phase), warnings, ...
    Raises:
        ValueError for arrays of the wrong shape or dtype, coordinates that
        are not finite, indices out of range; TypeError for an unknown
        option; vtm.Error for a surface vtm refuses (code 65), a bad option
        value (64), a cancelled run (75). Ctrl-C raises KeyboardInterrupt
        within an iteration; an exception raised by progress or sizing is
        raised again here.

    The same V, F, options and seed give the same arrays, bit for bit, on
    any number of threads, and the same as the vtm CLI's output. The GIL is
    released while meshing.
    """
    return _vtm.tetrahedralize(V, F, dict(options), bool(info))


def mesh(materials, voids=None, *, info=False, triangle_refs=False, **options):
    """Meshes several materials in one mesh: each a closed surface, whose
    tets get its label (1, 2, ... in the order of the list).

    A point belongs to the innermost surface containing it (the one of
    smallest enclosed volume): a surface inside another is a material
    embedded in it, the outer material being the region between them.
    Surfaces may touch where their triangles coincide (the same three
    vertex positions: an interface shared by two materials), never cross.

    Inputs:
        materials  list of surfaces, each a (V, F) pair as tetrahedralize
                   takes them: V (n, 3) real, F (k, 3) integer, closed;
                   materials[i] is label i + 1
        voids      list of (V, F) pairs (or None): closed surfaces whose
                   inside is no material (removed from the mesh)
        info       also return the figures of the run as a dict
        triangle_refs  also return the ref of every triangle
    Outputs:
        points     (N, 3) float64: the mesh vertices (N is the budget
                   `vertices` for the whole mesh, shared by the materials)
        tets       (M, 4) int64: positively oriented tetrahedra
        triangles  (B, 3) int64: the outer boundary and every interface
                   triangle, each once, its normal toward the smaller label
                   (outside and voids are 0)
        labels     (M,) int32: the label of each tet's material, 1, 2, ...
        triangle_refs  (B,) int32 (when triangle_refs=True): i on the outer
                   boundary of material i, 1000 i + j on the interface
                   between materials i < j
        info       (when info=True) dict: tetrahedralize's, and "materials",
                   per label: label, input_volume (its region in the input),
                   boundary_triangles, interface_triangles (in the input);
                   "material_relabelled", the tets relabelled so that
                   every material is a valid sub-mesh
    Raises:
        TypeError when materials or voids is not a list of (V, F) pairs,
        and the errors of tetrahedralize; vtm.Error (code 65) for surfaces
        that cross, overlap without coinciding or touch along faces
        triangulated differently, naming both and a triangle of each.

    With a list of one surface and no voids, points, tets and triangles are
    tetrahedralize's, bit for bit, and every label is 1. vtm.write(path,
    points, tets, triangles, tet_refs=labels, triangle_refs=refs) keeps the
    labels (Medit refs, Gmsh physical tags, VTK "region").
    """
    return _vtm.mesh(materials, voids, dict(options), bool(info), bool(triangle_refs))


def read_surface(path):
    """Reads a triangle surface (OFF, OBJ, STL ASCII or binary, PLY),
    chosen by the extension. Returns (V, F): (n, 3) float64 and (k, 3)
    int64 arrays. Raises vtm.Error (code 66 cannot open, 65 malformed, with
    the file and line)."""
    return _vtm.read_surface(str(path))


def mesh_file(path, *, info=False, **options):
    """Reads a closed surface file (OFF, OBJ, STL, PLY) and meshes it.

    Returns a meshio.Mesh (cells "tetra" and "triangle") when meshio can be
    imported, else a dict {"points", "tets", "triangles"} of numpy arrays;
    with info=True, a pair (mesh, info dict). Options and errors are those
    of tetrahedralize.
    """
    V, F = read_surface(path)
    result = tetrahedralize(V, F, info=info, **options)
    points, tets, triangles = result[:3]
    try:
        import meshio
    except ImportError:
        mesh = {"points": points, "tets": tets, "triangles": triangles}
    else:
        mesh = meshio.Mesh(points, [("tetra", tets), ("triangle", triangles)])
    return (mesh, result[3]) if info else mesh


_with_options(tetrahedralize, ["V", "F"])
_with_options(mesh, ["materials", ("voids", None)], [("triangle_refs", False)])
_with_options(mesh_file, ["path"])


def write(path, points, tets, triangles=None, *, tet_refs=None, triangle_refs=None, msh22=False):
    """Writes a tet mesh; the format follows the extension of path: .mesh
    (Medit), .vtk, .vtu, .msh (Gmsh 4.1, or 2.2 with msh22=True), .ele or
    .node (TetGen .node/.ele/.face). The file is written under a temporary
    name and renamed when complete: a failure leaves no partial file.

    Inputs: points (n, 3), tets (m, 4), optional triangles (k, 3), tet_refs
    (m,) and triangle_refs (k,) integer labels (Medit refs, Gmsh physical
    tags, VTK cell data "region").
    Raises ValueError for bad arrays, vtm.Error (64 unknown extension, 73
    cannot write).
    """
    _vtm.write(str(path), points, tets, triangles, tet_refs, triangle_refs, bool(msh22))


def read(path, *, triangles=False, refs=False):
    """Reads a tet mesh (.mesh, .vtk, .msh 2.2 or 4.1, TetGen .ele/.node).

    Returns (points, tets); with triangles=True also the triangles, and with
    refs=True also tet_refs and triangle_refs (empty arrays when the file has
    none): (points, tets[, triangles][, tet_refs, triangle_refs]).
    Raises vtm.Error (64 unknown extension, 66 cannot open, 65 malformed).
    """
    d = _vtm.read(str(path))
    out = [d["points"], d["tets"]]
    if triangles:
        out.append(d["triangles"])
    if refs:
        out += [d["tet_refs"], d["triangle_refs"]]
    return tuple(out)


def quality(points, tets, triangles=None, *, surface=None, triangles_must_be_boundary=True):
    """The quality report of a tet mesh, as `vtm quality` prints it, as a dict.

    Inputs: points (n, 3), tets (m, 4); optional triangles (k, 3) (checked
    to be the boundary of the tets unless triangles_must_be_boundary is
    False); surface=(V, F), the input surface, adds the distance between
    the mesh boundary and it (percent of its bounding box diagonal).
    Returns: vertices, tets, boundary_triangles, volume, radius_ratio_min,
    radius_ratio_mean, radius_ratio_histogram (20 bins over [0, 1]),
    slivers (radius ratio < 0.25), dihedral_min, dihedral_max (degrees),
    dihedral_histogram (18 bins), inverted, valid, problems, notes and,
    with a surface, distance_mean_percent and distance_max_percent.
    """
    V, F = surface if surface is not None else (None, None)
    return _vtm.quality(points, tets, triangles, V, F, bool(triangles_must_be_boundary))
