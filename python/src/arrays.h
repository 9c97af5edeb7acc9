// The numpy side of the binding: validated input arrays, output arrays.
// Inputs may be any array-like of the right shape, C-contiguous or not;
// they are copied into vtm's flat arrays (the copy is tiny next to a mesh).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <string>
#include <vector>

namespace vtm_python {

namespace py = pybind11;

// An (n, 3) array of real numbers, all finite, as x, y, z per row.
// Throws py::value_error naming `what`, the shape or the first bad entry.
std::vector<double> points_from(py::handle obj, const char* what);

// An (m, columns) array of integers in [0, num_points), as rows of indices.
// Throws py::value_error naming `what`, the shape, the dtype or the first
// index out of range.
std::vector<uint32_t> indices_from(py::handle obj, const char* what, int columns,
                                   size_t num_points);

// A 1-D array of m integers (refs, labels), or empty for None.
std::vector<int> refs_from(py::handle obj, const char* what, size_t m);

// Flat arrays back to numpy: (n, columns) float64 and int64 arrays.
py::array_t<double> points_array(const std::vector<double>& xyz);
py::array_t<int64_t> indices_array(const std::vector<uint32_t>& flat, int columns);
py::array_t<int64_t> refs_array(const std::vector<int>& refs);
// m labels (refs) as int32, 0 where refs is empty.
py::array_t<int32_t> labels_array(const std::vector<int>& refs, size_t m);

}  // namespace vtm_python
