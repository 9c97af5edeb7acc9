// The compiled half of the Python module `vtm` (imported as vtm._vtm; the
// package's __init__.py adds keyword signatures, docstrings and meshio).
// Only the public API of vtm.h is used. The GIL is released while meshing;
// Python callbacks (progress, sizing) take it back for each call, and a
// pending KeyboardInterrupt or an exception they raise cancels the run and
// is raised again in the caller.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "arrays.h"
#include "options.h"
#include "vtm.h"

namespace py = pybind11;
using namespace vtm_python;

namespace {

// vtm.Error, created once at import; never freed (it lives as long as the
// interpreter, and a static py::object would be released after it).
PyObject* g_error_type = nullptr;

void raise_vtm_error(const vtm::Error& e) {
  py::object error = py::reinterpret_borrow<py::object>(g_error_type)(e.what());
  error.attr("code") = int(e.code());
  PyErr_SetObject(g_error_type, error.ptr());
}

// Raises a Python exception kept from a callback, if there is one.
void raise_if_kept(std::optional<py::error_already_set>& kept) {
  if (!kept) return;
  py::error_already_set e = std::move(*kept);
  kept.reset();
  throw e;
}

// What the Python callbacks of one run share: the callables and the first
// Python exception raised in them (or KeyboardInterrupt), kept to be raised
// again once vtm::mesh has returned. Only touched with the GIL held.
struct Callbacks {
  py::object progress = py::none(), sizing = py::none();
  std::optional<py::error_already_set> error;

  bool keep_going(const vtm::Progress& p) {
    py::gil_scoped_acquire gil;
    if (error) return false;
    if (PyErr_CheckSignals() != 0) {  // Ctrl-C while the GIL was released
      error.emplace();
      return false;
    }
    // Polls (every 20 ms within a phase) only carry Ctrl-C: the user's
    // callback hears of phases and iterations.
    if (progress.is_none() || p.poll) return true;
    try {
      py::object answer = progress(p.phase, p.iteration, p.iterations);
      return answer.is_none() || PyObject_IsTrue(answer.ptr()) != 0;
    } catch (py::error_already_set& e) {
      error.emplace(std::move(e));
      return false;
    }
  }

  double size_at(const double* x) {
    py::gil_scoped_acquire gil;
    if (error) return 1.0;  // the run stops at the next progress call
    try {
      return py::cast<double>(sizing(x[0], x[1], x[2]));
    } catch (py::error_already_set& e) {
      error.emplace(std::move(e));
      return 1.0;
    } catch (const py::cast_error&) {
      PyErr_SetString(PyExc_TypeError, "the sizing function must return a number");
      error.emplace();
      return 1.0;
    }
  }

  void raise_kept() { raise_if_kept(error); }
};

// The surface of arrays V, F; errors name them "V" and "F", after prefix
// ("materials[1] V") if one is given.
vtm::Surface surface_from(py::handle V, py::handle F, const std::string& prefix = "") {
  const std::string v = prefix.empty() ? "V" : prefix + " V",
                    f = prefix.empty() ? "F" : prefix + " F";
  vtm::Surface s;
  s.points = points_from(V, v.c_str());
  s.triangles = indices_from(F, f.c_str(), 3, s.num_vertices());
  return s;
}

py::dict info_dict(const vtm::MeshInfo& i) {
  py::dict d;
  d["repairs"] = i.repairs;
  d["crease_edges"] = i.crease_edges;
  d["corners"] = i.corners;
  d["crease_candidates"] = i.crease_candidates;
  d["feature_scale"] = i.feature_scale;
  d["crowded_creases"] = i.crowded_creases;
  d["crowded_keep_vertices"] = i.crowded_keep_vertices;
  d["surface_samples"] = i.surface_samples;
  d["crease_samples"] = i.crease_samples;
  d["lfs_min"] = i.lfs_min;
  d["lfs_median"] = i.lfs_median;
  d["lfs_max"] = i.lfs_max;
  d["grid"] = py::make_tuple(i.grid[0], i.grid[1], i.grid[2]);
  d["edge_scale"] = i.edge_scale;
  d["iterations"] = i.iterations;
  d["sites"] = i.sites;
  d["budget_retries"] = i.budget_retries;
  d["refinement"] = i.refinement;
  d["seconds_delaunay"] = i.seconds_delaunay;
  d["seconds_quadrature"] = i.seconds_quadrature;
  d["seconds_update"] = i.seconds_update;
  d["last_move"] = i.last_move;
  d["selective_from"] = i.selective_from;
  d["teleported"] = i.teleported;
  d["captures_refused"] = i.captures_refused;
  d["late_captures"] = i.late_captures;
  d["vertex_updates"] = i.vertex_updates;
  d["sample_walks"] = i.sample_walks;
  d["dropped_vertices"] = i.dropped_vertices;
  d["refilled_vertices"] = i.refilled_vertices;
  d["islands_dropped"] = i.islands_dropped;
  d["slivers_before"] = i.slivers_before;
  d["slivers_after"] = i.slivers_after;
  d["sliver_moves"] = i.sliver_moves;
  d["improve_flips"] = i.improve_flips;
  d["improve_moves"] = i.improve_moves;
  d["volume_moves"] = i.volume_moves;
  d["bad_tets_before"] = i.bad_tets_before;
  d["bad_tets_after"] = i.bad_tets_after;
  d["peeled_tets"] = i.peeled_tets;
  d["floor_flips"] = i.floor_flips;
  d["floor_collapses"] = i.floor_collapses;
  d["floor_moves"] = i.floor_moves;
  d["features_released"] = i.features_released;
  py::dict seconds;
  for (const auto& [phase, s] : i.seconds) seconds[py::str(phase)] = s;
  d["seconds"] = seconds;
  d["warnings"] = i.warnings;
  return d;
}

py::dict quality_dict(const vtm::QualityReport& q) {
  py::dict d;
  d["vertices"] = q.vertices;
  d["tets"] = q.tets;
  d["boundary_triangles"] = q.boundary_triangles;
  d["volume"] = q.volume;
  d["radius_ratio_min"] = q.radius_ratio_min;
  d["radius_ratio_mean"] = q.radius_ratio_mean;
  d["radius_ratio_histogram"] =
      std::vector<size_t>(q.radius_ratio_histogram.begin(), q.radius_ratio_histogram.end());
  d["slivers"] = q.slivers;
  d["dihedral_min"] = q.dihedral_min;
  d["dihedral_max"] = q.dihedral_max;
  d["dihedral_histogram"] =
      std::vector<size_t>(q.dihedral_histogram.begin(), q.dihedral_histogram.end());
  d["inverted"] = q.inverted;
  d["valid"] = q.problems.empty();
  d["problems"] = q.problems;
  d["notes"] = q.notes;
  if (q.has_surface_distance) {
    d["distance_mean_percent"] = q.distance_mean_percent;
    d["distance_max_percent"] = q.distance_max_percent;
  }
  return d;
}

py::dict default_options() {
  const vtm::Options o;
  py::dict d;
  for (const OptionField& f : option_fields()) d[f.name] = f.get(o);
  d["sizing"] = py::none();
  d["progress"] = py::none();
  return d;
}

py::list option_docs() {
  py::list docs;
  for (const OptionField& f : option_fields()) docs.append(py::make_tuple(f.name, f.doc));
  docs.append(py::make_tuple("sizing",
                             "callable sizing(x, y, z) -> relative size > 0, in place "
                             "of the automatic field (gradation is then ignored)"));
  docs.append(py::make_tuple("progress",
                             "callable progress(phase, iteration, iterations); "
                             "returning False cancels (vtm.Error, code 75)"));
  return docs;
}

// The options of a run, the callables (progress, sizing) taken out of the
// dict into callbacks and wired to the library.
vtm::Options run_options(py::dict options, Callbacks& callbacks, const char* function) {
  if (options.contains("progress")) {
    callbacks.progress = options["progress"];
    PyDict_DelItemString(options.ptr(), "progress");
  }
  if (options.contains("sizing")) {
    callbacks.sizing = options["sizing"];
    PyDict_DelItemString(options.ptr(), "sizing");
  }
  for (py::handle f : {callbacks.progress, callbacks.sizing})
    if (!f.is_none() && !PyCallable_Check(f.ptr()))
      throw py::type_error("progress and sizing must be callables or None");
  vtm::Options o = options_from(options, function);
  o.progress = [&callbacks](const vtm::Progress& p) { return callbacks.keep_going(p); };
  if (!callbacks.sizing.is_none())
    o.sizing = [&callbacks](const double* x) { return callbacks.size_at(x); };
  return o;
}

// Runs mesher() with the GIL released; a Python exception kept by a callback
// is raised in place of the library's Cancelled error.
template <class Mesher>
vtm::TetMesh run_released(Callbacks& callbacks, Mesher mesher) {
  vtm::TetMesh m;
  try {
    py::gil_scoped_release release;
    m = mesher();
  } catch (const vtm::Error&) {
    callbacks.raise_kept();  // the callback's exception is the cause
    throw;
  }
  callbacks.raise_kept();
  return m;
}

py::tuple tetrahedralize(py::handle V, py::handle F, py::dict options, bool with_info) {
  Callbacks callbacks;
  const vtm::Options o = run_options(options, callbacks, "tetrahedralize");
  const vtm::Surface surface = surface_from(V, F);
  vtm::MeshInfo info;
  const vtm::TetMesh m = run_released(callbacks, [&] { return vtm::mesh(surface, o, &info); });
  py::tuple arrays = py::make_tuple(points_array(m.points), indices_array(m.tets, 4),
                                    indices_array(m.triangles, 3));
  if (!with_info) return arrays;
  return py::make_tuple(arrays[0], arrays[1], arrays[2], info_dict(info));
}

// A list of surfaces, each a (V, F) pair as tetrahedralize takes them;
// errors name the list and the item ("materials[1] V must be ...").
std::vector<vtm::Surface> surfaces_from(py::handle list, const std::string& what) {
  if (!PySequence_Check(list.ptr()) || py::isinstance<py::str>(list) ||
      py::isinstance<py::array>(list))
    throw py::type_error(what + " must be a list of (V, F) pairs");
  const py::sequence items = py::reinterpret_borrow<py::sequence>(list);
  std::vector<vtm::Surface> out;
  for (size_t i = 0; i < items.size(); ++i) {
    const std::string item = what + "[" + std::to_string(i) + "]";
    const py::object pair = items[i];
    if (!PySequence_Check(pair.ptr()) || py::isinstance<py::str>(pair) ||
        PySequence_Size(pair.ptr()) != 2) {
      PyErr_Clear();
      throw py::type_error(item + " must be a (V, F) pair: V (n, 3) points, F (k, 3) triangles");
    }
    const py::sequence vf = py::reinterpret_borrow<py::sequence>(pair);
    const py::object V = vf[0], F = vf[1];
    out.push_back(surface_from(V, F, item));
  }
  return out;
}

py::dict material_info_dict(const vtm::MaterialInfo& m) {
  py::dict d;
  d["label"] = m.label;
  d["input_volume"] = m.input_volume;
  d["boundary_triangles"] = m.boundary_triangles;
  d["interface_triangles"] = m.interface_triangles;
  return d;
}

py::tuple mesh_materials(py::handle materials, py::handle voids, py::dict options, bool with_info,
                         bool with_triangle_refs) {
  Callbacks callbacks;
  const vtm::Options o = run_options(options, callbacks, "mesh");
  const std::vector<vtm::Surface> in = surfaces_from(materials, "materials");
  const std::vector<vtm::Surface> out =
      voids.is_none() ? std::vector<vtm::Surface>() : surfaces_from(voids, "voids");
  if (in.empty()) throw py::value_error("materials must hold at least one (V, F) pair");
  vtm::MeshInfo info;
  const vtm::TetMesh m = run_released(callbacks, [&] { return vtm::mesh(in, out, o, &info); });
  py::list result;
  result.append(points_array(m.points));
  result.append(indices_array(m.tets, 4));
  result.append(indices_array(m.triangles, 3));
  result.append(labels_array(m.tet_refs, m.num_tets()));
  if (with_triangle_refs) result.append(labels_array(m.triangle_refs, m.triangles.size() / 3));
  if (with_info) {
    py::dict d = info_dict(info);
    py::list rows;
    for (const vtm::MaterialInfo& mi : info.materials) rows.append(material_info_dict(mi));
    d["materials"] = rows;
    d["material_relabelled"] = info.material_relabelled;
    result.append(d);
  }
  return py::tuple(result);
}

py::tuple read_surface(const std::string& path) {
  vtm::Surface s;
  {
    py::gil_scoped_release release;
    s = vtm::read_surface(path);
  }
  return py::make_tuple(points_array(s.points), indices_array(s.triangles, 3));
}

vtm::TetMesh tet_mesh_from(py::handle points, py::handle tets, py::handle triangles,
                           py::handle tet_refs, py::handle triangle_refs) {
  vtm::TetMesh m;
  m.points = points_from(points, "points");
  m.tets = indices_from(tets, "tets", 4, m.num_vertices());
  if (!triangles.is_none()) m.triangles = indices_from(triangles, "triangles", 3, m.num_vertices());
  m.tet_refs = refs_from(tet_refs, "tet_refs", m.num_tets());
  m.triangle_refs = refs_from(triangle_refs, "triangle_refs", m.triangles.size() / 3);
  return m;
}

void write_file(const std::string& path, py::handle points, py::handle tets, py::handle triangles,
                py::handle tet_refs, py::handle triangle_refs, bool msh22) {
  const vtm::TetMesh m = tet_mesh_from(points, tets, triangles, tet_refs, triangle_refs);
  vtm::WriteOptions w;
  w.msh22 = msh22;
  // Ctrl-C stops a long write (the temporary file removed, an old file at
  // path left as it was) and is raised as KeyboardInterrupt.
  std::optional<py::error_already_set> interrupt;
  w.cancelled = [&interrupt] {
    py::gil_scoped_acquire gil;
    if (!interrupt && PyErr_CheckSignals() != 0) interrupt.emplace();
    return bool(interrupt);
  };
  try {
    py::gil_scoped_release release;
    vtm::write_mesh(path, m, w);
  } catch (const vtm::Error&) {
    raise_if_kept(interrupt);  // Ctrl-C is the cause
    throw;
  }
}

py::dict read_file(const std::string& path) {
  vtm::TetMesh m;
  {
    py::gil_scoped_release release;
    m = vtm::read_mesh(path);
  }
  py::dict d;
  d["points"] = points_array(m.points);
  d["tets"] = indices_array(m.tets, 4);
  d["triangles"] = indices_array(m.triangles, 3);
  d["tet_refs"] = refs_array(m.tet_refs);
  d["triangle_refs"] = refs_array(m.triangle_refs);
  return d;
}

py::dict quality(py::handle points, py::handle tets, py::handle triangles, py::handle V,
                 py::handle F, bool triangles_must_be_boundary) {
  const vtm::TetMesh m = tet_mesh_from(points, tets, triangles, py::none(), py::none());
  std::optional<vtm::Surface> surface;
  if (!V.is_none() || !F.is_none()) surface = surface_from(V, F);
  vtm::QualityOptions q;
  q.triangles_must_be_boundary = triangles_must_be_boundary;
  vtm::QualityReport report;
  {
    py::gil_scoped_release release;
    report = vtm::quality_report(m, surface ? &*surface : nullptr, q);
  }
  return quality_dict(report);
}

}  // namespace

PYBIND11_MODULE(_vtm, m) {
  m.doc() = "vtm's compiled core; use the package vtm, which documents every function.";
  g_error_type = PyErr_NewExceptionWithDoc(
      "vtm.Error",
      "A vtm failure; .code is the sysexits code the CLI exits with: 64 usage, 65 bad input, "
      "66 cannot open, 70 internal, 73 cannot create, 75 cancelled.",
      nullptr, nullptr);
  m.attr("Error") = py::reinterpret_borrow<py::object>(g_error_type);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const vtm::Error& e) {
      raise_vtm_error(e);
    }
  });
  m.def("version", &vtm::version);
  m.def("default_options", &default_options);
  m.def("option_docs", &option_docs);
  m.def("tetrahedralize", &tetrahedralize, py::arg("V"), py::arg("F"), py::arg("options"),
        py::arg("info"));
  m.def("mesh", &mesh_materials, py::arg("materials"), py::arg("voids"), py::arg("options"),
        py::arg("info"), py::arg("triangle_refs"));
  m.def("read_surface", &read_surface, py::arg("path"));
  m.def("write", &write_file, py::arg("path"), py::arg("points"), py::arg("tets"),
        py::arg("triangles"), py::arg("tet_refs"), py::arg("triangle_refs"), py::arg("msh22"));
  m.def("read", &read_file, py::arg("path"));
  m.def("quality", &quality, py::arg("points"), py::arg("tets"), py::arg("triangles"), py::arg("V"),
        py::arg("F"), py::arg("triangles_must_be_boundary"));
}
