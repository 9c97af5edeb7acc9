// vtm::Options as Python keywords: one table, so that every option has the
// C++ name, the C++ default and a one-line description, and none is
// forgotten when Options grows (the tests compare the table with Options).
#pragma once

#include <pybind11/pybind11.h>

#include <functional>
#include <vector>

#include "vtm.h"

namespace vtm_python {

namespace py = pybind11;

struct OptionField {
  const char* name;
  const char* doc;
  std::function<py::object(const vtm::Options&)> get;
  // Throws py::type_error / py::value_error for a value of the wrong kind.
  std::function<void(vtm::Options&, py::handle)> set;
};

// Every option of vtm::Options but the two callables (sizing, progress),
// which the module wraps itself, in the order of vtm.h.
const std::vector<OptionField>& option_fields();

// The options of a dict {name: value}; an unknown name is a TypeError, as
// for an unexpected keyword argument.
vtm::Options options_from(const py::dict& given, const char* function);

}  // namespace vtm_python
