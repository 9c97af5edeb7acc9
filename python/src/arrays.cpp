#include "arrays.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>

namespace vtm_python {

namespace {

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// The array of obj (no copy when it is one already), with its dtype kind
// checked: `kinds` lists numpy's kind letters accepted.
py::array as_array(py::handle obj, const char* what, const char* kinds, const char* wanted) {
  py::array a = py::array::ensure(obj);
  if (!a) {
    PyErr_Clear();
    throw py::value_error(std::string(what) + " must be a numpy array or a nested sequence of " +
                          wanted);
  }
  const char kind = a.dtype().kind();
  if (std::strchr(kinds, kind) == nullptr)
    throw py::value_error(std::string(what) + " must hold " + wanted + ", not dtype " +
                          std::string(py::str(a.dtype())));
  return a;
}

void check_shape(const py::array& a, const char* what, int columns, const char* rows) {
  if (a.ndim() != 2 || a.shape(1) != columns)
    throw py::value_error(std::string(what) + " must be an (" + rows + ", " +
                          std::to_string(columns) + ") array, not shape " + shape_text(a));
}

}  // namespace

std::vector<double> points_from(py::handle obj, const char* what) {
  py::array a = as_array(obj, what, "biuf", "real numbers");
  check_shape(a, what, 3, "n");
  auto c = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  const double* p = c.data();
  std::vector<double> xyz(p, p + c.size());
  for (size_t i = 0; i < xyz.size(); ++i)
    if (!std::isfinite(xyz[i]))
      throw py::value_error(std::string(what) + "[" + std::to_string(i / 3) + ", " +
                            std::to_string(i % 3) + "] is not a finite number");
  return xyz;
}

std::vector<uint32_t> indices_from(py::handle obj, const char* what, int columns,
                                   size_t num_points) {
  py::array a = as_array(obj, what, "iu", "integers");
  check_shape(a, what, columns, "m");
  auto c = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  const int64_t* p = c.data();
  std::vector<uint32_t> flat(size_t(c.size()));
  for (size_t i = 0; i < flat.size(); ++i) {
    if (p[i] < 0 || uint64_t(p[i]) >= num_points)
      throw py::value_error(std::string(what) + "[" + std::to_string(i / columns) + ", " +
                            std::to_string(i % columns) + "] = " + std::to_string(p[i]) +
                            " is out of range (" + std::to_string(num_points) + " points)");
    flat[i] = uint32_t(p[i]);
  }
  return flat;
}

std::vector<int> refs_from(py::handle obj, const char* what, size_t m) {
  if (obj.is_none()) return {};
  py::array a = as_array(obj, what, "iu", "integers");
  if (a.ndim() != 1 || size_t(a.shape(0)) != m)
    throw py::value_error(std::string(what) + " must be a 1-D array of " + std::to_string(m) +
                          " integers, not shape " + shape_text(a));
  auto c = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  std::vector<int> refs(m);
  for (size_t i = 0; i < m; ++i) {
    if (c.data()[i] < INT32_MIN || c.data()[i] > INT32_MAX)
      throw py::value_error(std::string(what) + "[" + std::to_string(i) +
                            "] does not fit in 32 bits");
    refs[i] = int(c.data()[i]);
  }
  return refs;
}

py::array_t<double> points_array(const std::vector<double>& xyz) {
  py::array_t<double> a({py::ssize_t(xyz.size() / 3), py::ssize_t(3)});
  std::copy(xyz.begin(), xyz.end(), a.mutable_data());
  return a;
}

py::array_t<int64_t> indices_array(const std::vector<uint32_t>& flat, int columns) {
  py::array_t<int64_t> a({py::ssize_t(flat.size() / columns), py::ssize_t(columns)});
  std::copy(flat.begin(), flat.end(), a.mutable_data());
  return a;
}

py::array_t<int64_t> refs_array(const std::vector<int>& refs) {
  py::array_t<int64_t> a(py::ssize_t(refs.size()));
  std::copy(refs.begin(), refs.end(), a.mutable_data());
  return a;
}

py::array_t<int32_t> labels_array(const std::vector<int>& refs, size_t m) {
  py::array_t<int32_t> a{py::ssize_t(m)};
  int32_t* out = a.mutable_data();
  for (size_t i = 0; i < m; ++i) out[i] = i < refs.size() ? int32_t(refs[i]) : 0;
  return a;
}

}  // namespace vtm_python
