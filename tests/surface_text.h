// A surface as the text of an OFF or OBJ file, for the command-line tests.
#pragma once

#include <sstream>
#include <string>

#include "vtm.h"

namespace vtm_test {

// OFF, coordinates as %.17g (they read back bitwise equal).
inline std::string off_text(const vtm::Surface& s) {
  std::ostringstream out;
  out.precision(17);
  out << "OFF\n" << s.num_vertices() << " " << s.num_triangles() << " 0\n";
  for (size_t v = 0; v < s.num_vertices(); ++v)
    out << s.points[3 * v] << " " << s.points[3 * v + 1] << " " << s.points[3 * v + 2] << "\n";
  for (size_t t = 0; t < s.num_triangles(); ++t)
    out << "3 " << s.triangles[3 * t] << " " << s.triangles[3 * t + 1] << " "
        << s.triangles[3 * t + 2] << "\n";
  return out.str();
}

// OBJ: "v x y z" and "f a b c", 1-based.
inline std::string obj_text(const vtm::Surface& s) {
  std::ostringstream out;
  out.precision(17);
  for (size_t v = 0; v < s.num_vertices(); ++v)
    out << "v " << s.points[3 * v] << " " << s.points[3 * v + 1] << " " << s.points[3 * v + 2]
        << "\n";
  for (size_t t = 0; t < s.num_triangles(); ++t)
    out << "f " << s.triangles[3 * t] + 1 << " " << s.triangles[3 * t + 1] + 1 << " "
        << s.triangles[3 * t + 2] + 1 << "\n";
  return out.str();
}

}  // namespace vtm_test
