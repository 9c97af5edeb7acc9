// Small helpers on 3-vectors stored as raw doubles (the engine keeps points
// in flat arrays, 3 per point; there is no vector class). Each is the
// formula written out in a fixed order, and the engine is compiled with
// -ffp-contract=off, so calling them gives bitwise the results of the
// spelled-out expressions they replace.
#pragma once

#include <cmath>

namespace vtm {
namespace vec3 {

// r = a - b.
inline void sub(const double* a, const double* b, double* r) {
  r[0] = a[0] - b[0];
  r[1] = a[1] - b[1];
  r[2] = a[2] - b[2];
}
// r = u x v (r must not alias u or v).
inline void cross(const double* u, const double* v, double* r) {
  r[0] = u[1] * v[2] - u[2] * v[1];
  r[1] = u[2] * v[0] - u[0] * v[2];
  r[2] = u[0] * v[1] - u[1] * v[0];
}
inline double dot(const double* u, const double* v) {
  return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}
inline double norm(const double* u) { return std::sqrt(dot(u, u)); }
// |b - a|.
inline double distance(const double* a, const double* b) {
  const double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

}  // namespace vec3
}  // namespace vtm
