// Helpers shared by the tests: plain checks on surfaces and meshes, written once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <utility>

#include "vtm.h"

namespace vtm_test {

// The volume a closed, outward-oriented surface encloses (negative when
// inward): the sum of the signed tets from the origin to its triangles.
inline double signed_volume(const vtm::Surface& s) {
  double v = 0;
  for (size_t f = 0; f < s.num_triangles(); ++f) {
    const double* a = &s.points[3 * s.triangles[3 * f]];
    const double* b = &s.points[3 * s.triangles[3 * f + 1]];
    const double* c = &s.points[3 * s.triangles[3 * f + 2]];
    v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return v / 6;
}

// Every directed edge once, and its reverse once: closed, manifold, oriented.
inline bool closed_and_oriented(const vtm::Surface& s) {
  std::map<std::pair<uint32_t, uint32_t>, int> count;
  for (size_t f = 0; f < s.num_triangles(); ++f)
    for (int k = 0; k < 3; ++k) ++count[{s.triangles[3 * f + k], s.triangles[3 * f + (k + 1) % 3]}];
  for (const auto& [edge, n] : count) {
    if (n != 1) return false;
    auto back = count.find({edge.second, edge.first});
    if (back == count.end() || back->second != 1) return false;
  }
  return true;
}

// The volume of a tet mesh: the sum of its tets' signed volumes.
inline double mesh_volume(const vtm::TetMesh& m) { return vtm::quality_report(m).volume; }

}  // namespace vtm_test
