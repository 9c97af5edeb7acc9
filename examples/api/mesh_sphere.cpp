// A short program that meshes a surface through vtm's library API.
//
//   mesh_sphere [SURFACE.off] [OUT.mesh]
//
// Without arguments it meshes a sphere built in code with 2000 vertices and
// a gradation of 1, and writes sphere.mesh. It shows the three pieces a
// program needs: a surface (read or built), vtm::Options, and vtm::mesh,
// here through the Eigen overload (V, F -> TV, TT), with a progress
// callback and the one exception type, vtm::Error.
#include <cstdio>

#include "vtm.h"

int main(int argc, char** argv) {
  try {
    const vtm::Surface surface = argc > 1 ? vtm::read_surface(argv[1]) : vtm::make_sphere(1.0, 4);
    const char* out = argc > 2 ? argv[2] : "sphere.mesh";

    // The surface as Eigen matrices, as a libigl user would have it.
    Eigen::MatrixXd V(Eigen::Index(surface.num_vertices()), 3);
    Eigen::MatrixXi F(Eigen::Index(surface.num_triangles()), 3);
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      for (int k = 0; k < 3; ++k) V(i, k) = surface.points[size_t(3 * i + k)];
    for (Eigen::Index i = 0; i < F.rows(); ++i)
      for (int k = 0; k < 3; ++k) F(i, k) = int(surface.triangles[size_t(3 * i + k)]);

    vtm::Options options;
    options.vertices = 2000;
    options.gradation = 1.0;
    options.progress = [](const vtm::Progress& p) {
      if (!p.poll && p.iteration == p.iterations) std::printf("  %s: done\n", p.phase);
      return true;  // false would cancel: vtm::mesh then throws Error(Cancelled)
    };

    Eigen::MatrixXd TV;
    Eigen::MatrixXi TT, TF;
    vtm::MeshInfo info;
    vtm::mesh(V, F, TV, TT, &TF, options, &info);
    std::printf("%ld vertices, %ld tets, %ld boundary triangles, %d iterations\n", long(TV.rows()),
                long(TT.rows()), long(TF.rows()), info.iterations);

    // Back to vtm's flat arrays to write a file.
    vtm::TetMesh mesh;
    for (Eigen::Index i = 0; i < TV.rows(); ++i)
      for (int k = 0; k < 3; ++k) mesh.points.push_back(TV(i, k));
    for (Eigen::Index i = 0; i < TT.rows(); ++i)
      for (int k = 0; k < 4; ++k) mesh.tets.push_back(uint32_t(TT(i, k)));
    for (Eigen::Index i = 0; i < TF.rows(); ++i)
      for (int k = 0; k < 3; ++k) mesh.triangles.push_back(uint32_t(TF(i, k)));
    vtm::write_mesh(out, mesh);
    std::printf("wrote %s\n", out);
    return 0;
  } catch (const vtm::Error& e) {
    std::fprintf(stderr, "mesh_sphere: %s\n", e.what());
    return int(e.code());
  }
}
