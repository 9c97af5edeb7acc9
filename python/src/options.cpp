#include "options.h"

#include <cmath>
#include <cstdint>
#include <string>

namespace vtm_python {

namespace {

bool is_bool(py::handle v) {
  if (PyBool_Check(v.ptr())) return true;
  const std::string type = py::str(py::type::handle_of(v).attr("__name__"));
  return type == "bool_" || type == "bool";  // numpy.bool_
}

// A Python integer (or numpy integer; not a float, not a bool) in [lo, hi].
long long integer_of(py::handle v, const char* name, long long lo, long long hi) {
  if (is_bool(v) || !PyIndex_Check(v.ptr()))
    throw py::type_error(std::string(name) + " must be an integer, not " +
                         std::string(py::str(py::type::handle_of(v).attr("__name__"))));
  int overflow = 0;
  py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr()));
  if (!index) throw py::error_already_set();
  const long long x = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (overflow || x < lo || x > hi)
    throw py::value_error(std::string(name) + " must be in [" + std::to_string(lo) + ", " +
                          std::to_string(hi) + "]");
  return x;
}

double real_of(py::handle v, const char* name) {
  if (is_bool(v) ||
      !(PyFloat_Check(v.ptr()) || PyIndex_Check(v.ptr()) || py::hasattr(v, "__float__")) ||
      PyUnicode_Check(v.ptr()))
    throw py::type_error(std::string(name) + " must be a number");
  const double x = py::cast<double>(py::float_(py::reinterpret_borrow<py::object>(v)));
  if (!std::isfinite(x)) throw py::value_error(std::string(name) + " must be finite");
  return x;
}

template <class T>
OptionField integer_field(const char* name, const char* doc, T vtm::Options::*member, long long lo,
                          long long hi) {
  return {name, doc, [member](const vtm::Options& o) { return py::object(py::int_(o.*member)); },
          [member, name, lo, hi](vtm::Options& o, py::handle v) {
            o.*member = T(integer_of(v, name, lo, hi));
          }};
}

OptionField real_field(const char* name, const char* doc, double vtm::Options::*member) {
  return {name, doc, [member](const vtm::Options& o) { return py::object(py::float_(o.*member)); },
          [member, name](vtm::Options& o, py::handle v) { o.*member = real_of(v, name); }};
}

OptionField flag_field(const char* name, const char* doc, bool vtm::Options::*member) {
  return {name, doc, [member](const vtm::Options& o) { return py::object(py::bool_(o.*member)); },
          [member, name](vtm::Options& o, py::handle v) {
            if (!is_bool(v)) throw py::type_error(std::string(name) + " must be True or False");
            o.*member = PyObject_IsTrue(v.ptr()) == 1;
          }};
}

const char* refinement_name(vtm::Options::Refinement r) {
  switch (r) {
    case vtm::Options::Refinement::always:
      return "always";
    case vtm::Options::Refinement::never:
      return "never";
    default:
      return "automatic";
  }
}

OptionField refinement_field() {
  return {"refinement", "'automatic', 'always' or 'never': Delaunay refinement (paper 3.6)",
          [](const vtm::Options& o) { return py::object(py::str(refinement_name(o.refinement))); },
          [](vtm::Options& o, py::handle v) {
            const std::string s = PyUnicode_Check(v.ptr()) ? py::cast<std::string>(v) : "";
            if (s == "automatic")
              o.refinement = vtm::Options::Refinement::automatic;
            else if (s == "always")
              o.refinement = vtm::Options::Refinement::always;
            else if (s == "never")
              o.refinement = vtm::Options::Refinement::never;
            else
              throw py::value_error("refinement must be 'automatic', 'always' or 'never'");
          }};
}

// A sequence of numbers, one per material (0: automatic).
OptionField material_sizes_field() {
  return {"material_edge_lengths",
          "several materials: the target edge length inside each (a list, label order; 0: "
          "automatic)",
          [](const vtm::Options& o) {
            py::list sizes;
            for (double h : o.material_edge_lengths) sizes.append(py::float_(h));
            return py::object(sizes);
          },
          [](vtm::Options& o, py::handle v) {
            if (PyUnicode_Check(v.ptr()) || !PySequence_Check(v.ptr()))
              throw py::type_error("material_edge_lengths must be a sequence of numbers");
            std::vector<double> sizes;
            for (py::handle h : py::reinterpret_borrow<py::sequence>(v))
              sizes.push_back(real_of(h, "material_edge_lengths"));
            o.material_edge_lengths = std::move(sizes);
          }};
}

constexpr long long kMaxInt = INT32_MAX;
constexpr long long kMaxCount = INT64_MAX;

}  // namespace

const std::vector<OptionField>& option_fields() {
  using O = vtm::Options;
  static const std::vector<OptionField> fields = {
      integer_field("vertices", "the vertex budget N", &O::vertices, 0, kMaxCount),
      real_field("edge_length",
                 "if > 0: the target edge length where the sizing is finest (vertices ignored)",
                 &O::edge_length),
      real_field("gradation", "K of the sizing field: 0 uniform, larger grows faster inside",
                 &O::gradation),
      real_field("feature_angle", "creases sharper than this (degrees); 0: no features",
                 &O::feature_angle),
      integer_field("iterations", "at most this many Delaunay / relocation iterations",
                    &O::iterations, 0, kMaxInt),
      real_field("tolerance", "stop when no vertex moves more than this (edge lengths)",
                 &O::tolerance),
      refinement_field(),
      real_field("refinement_growth", "vertices added per refinement stage (fraction)",
                 &O::refinement_growth),
      integer_field("refinement_iterations", "iterations between refinement stages",
                    &O::refinement_iterations, 0, kMaxInt),
      integer_field("refinement_min_vertices", "the refinement is used from this budget up",
                    &O::refinement_min_vertices, 0, kMaxCount),
      integer_field("seed", "seed of every random choice (same seed, same mesh)", &O::seed, 0,
                    kMaxCount),
      real_field("selective_move", "selective updates below this move (0: off)",
                 &O::selective_move),
      integer_field("teleport_every", "teleportation period in iterations (0: off)",
                    &O::teleport_every, 0, kMaxInt),
      real_field("capture_area", "share of a boundary vertex's area that captures a vertex",
                 &O::capture_area),
      real_field("over_relaxation", "step factor of interior vertices early on, in (0, 2)",
                 &O::over_relaxation),
      flag_field("sliver_removal", "move the vertices of slivers after the optimisation",
                 &O::sliver_removal),
      flag_field("improvement", "flips, smoothing, volume fit and quality floor after extraction",
                 &O::improvement),
      integer_field("threads", "threads of the parallel passes (0: the hardware's)", &O::threads, 0,
                    1024),
      flag_field("allow_self_intersections", "proceed on a self-intersecting input",
                 &O::allow_self_intersections),
      flag_field("repair",
                 "mesh an imperfect input (holes, self-intersections, overlaps) by its winding "
                 "number",
                 &O::repair),
      integer_field("max_grid_nodes", "memory cap of the sizing grid, in nodes", &O::max_grid_nodes,
                    64, kMaxCount),
      integer_field("max_memory_bytes",
                    "refuse a vertex count whose estimated peak memory is above this (default: "
                    "80% of the machine's)",
                    &O::max_memory_bytes, 0, kMaxCount),
      material_sizes_field(),
  };
  return fields;
}

vtm::Options options_from(const py::dict& given, const char* function) {
  vtm::Options o;
  for (auto item : given) {
    const std::string name = py::cast<std::string>(item.first);
    const OptionField* field = nullptr;
    for (const OptionField& f : option_fields())
      if (name == f.name) field = &f;
    if (!field)
      throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" +
                           name + "'");
    field->set(o, item.second);
  }
  return o;
}

}  // namespace vtm_python
