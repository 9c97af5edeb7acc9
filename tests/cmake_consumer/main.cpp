// Links against an installed vtm: triangulates a cube's corners with the
// Delaunay kernel, then meshes a small torus and checks and measures the
// mesh through the public API.
#include <cstdio>

#include <delaunay/delaunay.h>
#include <vtm.h>

int main() {
  const double cube[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1, 1, 1, 1};
  vtm_delaunay::Delaunay dt;
  dt.build(cube, 8);
  vtm::Options o;
  o.vertices = 200;
  o.gradation = 0;
  const vtm::TetMesh m = vtm::mesh(vtm::make_torus(1.0, 0.4, 24, 12), o);
  const vtm::QualityReport r = vtm::quality_report(m);
  std::printf("vtm %s: %zu tets; torus: %zu tets, radius ratio min %.3f mean %.3f\n",
              vtm::version(), dt.num_finite_tets(), r.tets, r.radius_ratio_min,
              r.radius_ratio_mean);
  return dt.num_finite_tets() >= 5 && dt.check().empty() && vtm::check_mesh(m).empty() &&
                 r.problems.empty()
             ? 0
             : 1;
}
