// vtm.cpp — the whole engine as one translation unit.
//
// The engine lives in small files under vtm/, one purpose each, in one
// folder per stage (io, domain, sizing, optimise, report, util; each has a
// README), included here in the order of the paper's pipeline (§3).
// Including them keeps the drop-in promise: compiling vtm.cpp and
// delaunay/*.cpp is the whole build. The Delaunay kernel in delaunay/ is
// separate and usable alone; the pictures (examples/pictures/) are no part
// of the engine.
#include "vtm.h"

// Files and shapes.
#include "vtm/io/atomic_file.cpp"
#include "vtm/domain/shapes.cpp"
// §3.1 the input boundary: reading, validation and repair, queries.
#include "vtm/io/surface_io.cpp"
#include "vtm/domain/aabb_tree.cpp"
#include "vtm/domain/surface_check.cpp"
#include "vtm/domain/inside.cpp"
#include "vtm/domain/winding.cpp"
#include "vtm/domain/repair.cpp"
#include "vtm/domain/materials.cpp"
// §3.2 setup: sharp features, quadrature samples, local feature size.
#include "vtm/domain/features.cpp"
#include "vtm/domain/quadrature.cpp"
#include "vtm/domain/lfs.cpp"
// §3.3 the sizing field; §3.4 the initial sampling.
#include "vtm/sizing/sizing_field.cpp"
#include "vtm/sizing/initial_sampling.cpp"
#include "vtm/sizing/material_sizes.cpp"
// §3.5 the minimisation; §3.7 the extraction; improvement; the pipeline.
#include "vtm/optimise/odt.cpp"
#include "vtm/optimise/sliver.cpp"
#include "vtm/optimise/extract.cpp"
#include "vtm/optimise/labels.cpp"
#include "vtm/optimise/improve.cpp"
#include "vtm/optimise/volume_fit.cpp"
#include "vtm/optimise/worst_tets.cpp"
#include "vtm/memory_budget.cpp"
#include "vtm/mesher.cpp"
// Outputs: quality figures and mesh files.
#include "vtm/report/quality.cpp"
#include "vtm/io/io_mesh.cpp"
#include "vtm/io/io_read_mesh.cpp"
#include "vtm/io/io_read_vtu.cpp"

namespace vtm {

const char* version() { return "0.1.0"; }

namespace {

// V, F as a Surface; `what` names them in errors.
Surface surface_from(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const std::string& what) {
  if (V.cols() != 3 || F.cols() != 3)
    throw Error(Error::Code::BadInput, what + ": V and F must have 3 columns (got " +
                                           std::to_string(V.cols()) + " and " +
                                           std::to_string(F.cols()) + ")");
  Surface s;
  s.points.resize(size_t(V.rows()) * 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k) s.points[3 * size_t(i) + size_t(k)] = V(i, k);
  s.triangles.resize(size_t(F.rows()) * 3);
  for (Eigen::Index i = 0; i < F.rows(); ++i)
    for (int k = 0; k < 3; ++k) {
      const int v = F(i, k);
      if (v < 0 || v >= V.rows())
        throw Error(Error::Code::BadInput, what + ": F(" + std::to_string(i) + ", " +
                                               std::to_string(k) + ") = " + std::to_string(v) +
                                               " is not a row of V");
      s.triangles[3 * size_t(i) + size_t(k)] = uint32_t(v);
    }
  return s;
}

void matrices_from(const TetMesh& m, Eigen::MatrixXd& TV, Eigen::MatrixXi& TT,
                   Eigen::MatrixXi* TF) {
  TV.resize(Eigen::Index(m.num_vertices()), 3);
  for (size_t i = 0; i < m.num_vertices(); ++i)
    for (int k = 0; k < 3; ++k) TV(Eigen::Index(i), k) = m.points[3 * i + size_t(k)];
  TT.resize(Eigen::Index(m.num_tets()), 4);
  for (size_t i = 0; i < m.num_tets(); ++i)
    for (int k = 0; k < 4; ++k) TT(Eigen::Index(i), k) = int(m.tets[4 * i + size_t(k)]);
  if (TF) {
    const size_t nf = m.triangles.size() / 3;
    TF->resize(Eigen::Index(nf), 3);
    for (size_t i = 0; i < nf; ++i)
      for (int k = 0; k < 3; ++k) (*TF)(Eigen::Index(i), k) = int(m.triangles[3 * i + size_t(k)]);
  }
}

}  // namespace

void mesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, Eigen::MatrixXd& TV,
          Eigen::MatrixXi& TT, Eigen::MatrixXi* TF, const Options& options, MeshInfo* info) {
  const TetMesh m = mesh(surface_from(V, F, "mesh"), options, info);
  matrices_from(m, TV, TT, TF);
}

void mesh(const std::vector<std::pair<Eigen::MatrixXd, Eigen::MatrixXi>>& materials,
          Eigen::MatrixXd& TV, Eigen::MatrixXi& TT, Eigen::VectorXi& TL, Eigen::MatrixXi* TF,
          Eigen::VectorXi* TR, const Options& options, MeshInfo* info) {
  std::vector<Surface> surfaces;
  for (size_t i = 0; i < materials.size(); ++i)
    surfaces.push_back(surface_from(materials[i].first, materials[i].second,
                                    "mesh: material " + std::to_string(i + 1)));
  const TetMesh m = mesh(surfaces, options, info);
  matrices_from(m, TV, TT, TF);
  TL.resize(Eigen::Index(m.num_tets()));
  for (size_t i = 0; i < m.num_tets(); ++i) TL(Eigen::Index(i)) = m.tet_refs[i];
  if (TR) {
    TR->resize(Eigen::Index(m.triangle_refs.size()));
    for (size_t i = 0; i < m.triangle_refs.size(); ++i) (*TR)(Eigen::Index(i)) = m.triangle_refs[i];
  }
}

}  // namespace vtm
