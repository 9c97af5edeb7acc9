// What the fuzz targets check besides the sanitizers: a reader either
// returns well-formed arrays (indices in range, finite coordinates, refs of
// the right size) or throws vtm::Error(BadInput) whose message names the
// file. Anything else is a finding: the target aborts with the reason.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <string>
#include <vector>

#include "../../vtm.h"

namespace vtm_fuzz {

[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::abort();
}

inline void check_points(const std::vector<double>& points) {
  if (points.size() % 3 != 0) finding("points not a multiple of 3");
  for (double x : points)
    if (!std::isfinite(x)) finding("a coordinate that is not finite was accepted");
}

inline void check_indices(const std::vector<uint32_t>& indices, size_t per, size_t vertices,
                          const char* what) {
  if (indices.size() % per != 0) finding(std::string(what) + ": array size");
  for (uint32_t v : indices)
    if (v >= vertices) finding(std::string(what) + ": index out of range accepted");
}

inline void check_surface(const vtm::Surface& s) {
  check_points(s.points);
  check_indices(s.triangles, 3, s.num_vertices(), "surface triangles");
}

inline void check_tet_mesh(const vtm::TetMesh& m) {
  check_points(m.points);
  check_indices(m.tets, 4, m.num_vertices(), "tets");
  check_indices(m.triangles, 3, m.num_vertices(), "triangles");
  if (!m.tet_refs.empty() && m.tet_refs.size() != m.num_tets()) finding("tet_refs size");
  if (!m.triangle_refs.empty() && m.triangle_refs.size() != m.triangles.size() / 3)
    finding("triangle_refs size");
}

// Runs read(); an Error other than BadInput, or one whose message does not
// start with one of the file names and a ':', is a finding.
template <class Read>
void expect_clean(std::initializer_list<const char*> names, Read&& read) {
  try {
    read();
  } catch (const vtm::Error& e) {
    const std::string what = e.what();
    if (e.code() != vtm::Error::Code::BadInput)
      finding("error code " + std::to_string(int(e.code())) + ": " + what);
    for (const char* name : names)
      if (what.rfind(std::string(name) + ":", 0) == 0) return;
    finding("the message does not name the file: " + what);
  }
}

}  // namespace vtm_fuzz
