// vtm — Variational Tetrahedral Meshing (Alliez, Cohen-Steiner, Yvinec,
// Desbrun, SIGGRAPH 2005): the public API.
//
// Drop-in use: compile vtm.cpp and delaunay/*.cpp with Eigen and nanoflann
// on the include path, C++17 and -ffp-contract=off:
//   g++ -std=c++17 -O2 -ffp-contract=off -I/usr/include/eigen3 -c vtm.cpp delaunay/*.cpp
// vtm.cpp includes the engine's internal files from vtm/; there is nothing
// to generate or configure.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <utility>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace vtm {

// The library version, "MAJOR.MINOR.PATCH".
const char* version();

// The one exception type of the library. code() tells the kind of failure,
// numbered as the sysexits.h exit codes the CLI returns for it; what() says
// what went wrong and where (file and line, or element index).
class Error : public std::runtime_error {
 public:
  enum class Code : int {
    Usage = 64,         // a bad option or argument
    BadInput = 65,      // malformed or invalid input data
    CannotOpen = 66,    // an input file cannot be opened
    Internal = 70,      // a bug: an invariant did not hold
    CannotCreate = 73,  // an output file cannot be written
    Cancelled = 75,     // the progress callback asked to stop (EX_TEMPFAIL)
  };
  Error(Code code, const std::string& what) : std::runtime_error(what), code_(code) {}
  Code code() const { return code_; }

 private:
  Code code_;
};

// A closed triangle surface in flat arrays, 0-based indices. Triangles are
// counterclockwise seen from outside the domain once the surface has been
// validated (see read_surface).
struct Surface {
  std::vector<double> points;       // 3 per vertex: x, y, z
  std::vector<uint32_t> triangles;  // 3 per triangle

  size_t num_vertices() const { return points.size() / 3; }
  size_t num_triangles() const { return triangles.size() / 3; }
};

// Reads a triangle surface: OFF (and COFF/NOFF positions), OBJ, STL (ASCII
// or binary) or PLY (ASCII, binary little or big endian), chosen by the
// file's extension (case-insensitive). Polygons are fan-triangulated; STL
// vertices are welded by exact coordinates. Only reads: see
// prepare_surface for validation and repair.
// Throws Error: CannotOpen when the file cannot be read, BadInput naming
// the file, the line (or byte offset) and the problem for malformed content.
Surface read_surface(const std::string& path);

// Built-in shapes, closed and outward oriented, for demos and tests.
// A torus around the z axis: major radius R, minor radius r, nu segments
// around the axis and nv around the tube.
Surface make_torus(double R, double r, int nu, int nv);
// A sphere of radius r centred at the origin: an icosahedron subdivided
// `levels` times (20 * 4^levels triangles), vertices projected on the sphere.
Surface make_sphere(double r, int levels);
// An axis-aligned box [lo, hi], each face split into n x n squares of two
// triangles.
Surface make_box(const double lo[3], const double hi[3], int n);
// The union of the triangles of several surfaces (disjoint or nested).
Surface merge_surfaces(const std::vector<Surface>& parts);
// The same surface with every triangle's orientation reversed (for voids).
Surface flipped(Surface s);

// A tetrahedral mesh in flat arrays, 0-based indices.
struct TetMesh {
  std::vector<double> points;       // 3 per vertex: x, y, z
  std::vector<uint32_t> tets;       // 4 per tet, positively oriented
  std::vector<uint32_t> triangles;  // 3 per boundary triangle (may be empty)
  std::vector<int> triangle_refs;   // one per triangle, or empty (all 0)
  std::vector<int> tet_refs;        // one per tet, or empty (all 0)

  size_t num_vertices() const { return points.size() / 3; }
  size_t num_tets() const { return tets.size() / 4; }
};

// 80% of the machine's physical memory, in bytes (the default of
// Options::max_memory_bytes); SIZE_MAX when the system does not say.
size_t default_max_memory();

// Everything vtm::mesh can be told. The defaults give a good mesh of the
// requested size with no other choice.
struct Options {
  // The vertex budget N: the output has N vertices, up to the few that the
  // boundary repair of the extraction may drop (well under 1%).
  size_t vertices = 1000;
  // If > 0: the target edge length where the sizing field is smallest; the
  // vertex count then follows from the domain (vertices is ignored).
  double edge_length = 0;
  // The gradation K of the sizing field mu(x) = min_s [K |x - s| + lfs(s)]
  // (paper Eq. 9): 0 gives a uniform mesh, larger values let the tets grow
  // faster away from the boundary.
  double gradation = 1.0;
  // Sharp creases: edges whose faces' normals differ by more than this angle
  // (degrees), both between the edge's two triangles and between the mean
  // normals of the surface on either side over about one target edge (so
  // that scan noise and the facets of a coarsely tessellated curved surface
  // are not taken for creases), are fitted as creases; 0 turns feature
  // detection off.
  double feature_angle = 20.0;
  // Optimisation: at most this many Delaunay / relocation iterations; stop
  // earlier when no vertex moves more than tolerance times the local target
  // edge length.
  int iterations = 40;
  double tolerance = 1e-3;
  // Delaunay refinement (paper §3.6): start the optimisation with a
  // fraction of the budget and add refinement_growth (50%) more vertices at
  // the circumcenters of the largest tets (relative to the sizing) after
  // every refinement_iterations iterations, until the budget is reached;
  // then run `iterations` more. Used from refinement_min_vertices up; never:
  // all vertices from the start. automatic uses it when the surface has
  // sharp features (creases or corners): there it lifts the quality, while
  // on smooth surfaces it gives about the same quality in more time
  // (measured: README, "The tricks of §3.6").
  enum class Refinement { automatic, always, never };
  Refinement refinement = Refinement::automatic;
  double refinement_growth = 0.5;
  int refinement_iterations = 6;
  size_t refinement_min_vertices = 600;
  // Seed of every random choice (initial jitter, samples): the same input,
  // options and seed give the same mesh, bit for bit.
  uint64_t seed = 1;
  // Selective optimisation (paper §3.6): once 90% of the vertices move
  // less than selective_move edge lengths per iteration (0.02 is a good
  // value), update only the vertices of tets with radius ratio below 0.3
  // and their neighbours. Off (0) by default: it saves little here (the
  // Delaunay is rebuilt whole anyway) and the frozen vertices cost some
  // mean quality (README, "The tricks").
  double selective_move = 0;
  // Teleportation (paper §3.6): every teleport_every iterations of the
  // final stage (after boundary balancing, up to 80% of them), move the
  // interior vertices with the smallest Voronoi cells relative to the sizing
  // to the centroids of the worst interior tets (radius ratio below 0.3),
  // at most max(1, N / 1000) at a time. 0 turns it off.
  int teleport_every = 0;
  // The capture threshold: after the first iteration of each stage, an
  // interior vertex becomes a boundary vertex only if it is the nearest
  // vertex to at least capture_area of a typical boundary vertex's share
  // of the surface. Most vertices that take less are interior vertices of
  // the first layer touching a gap; jumping onto the surface they leave
  // slivers behind (the mean radius ratio rises on every bench model:
  // README, "The tricks of §3.6"). 0 gives the paper's rule: any
  // quadrature sample makes its nearest vertex a boundary vertex.
  double capture_area = 0.1;
  // Over-relaxation (beyond the paper): in the first 75% of the iterations
  // of each stage, an interior vertex moves over_relaxation times its Eq. 8
  // step. It converges in fewer iterations: 40 iterations at 1.2 give a
  // better mesh than 50 at 1 (README, "The tricks of §3.6"). In (0, 2); 1
  // gives the paper's update.
  double over_relaxation = 1.2;
  // After the optimisation, move the vertices of the remaining slivers
  // (inside tets with radius ratio below 0.4) to nearby positions that
  // improve their worst tet, judged by the local Delaunay; boundary vertices
  // move in their tangent plane. Off by default: the improvement after the
  // extraction (below) removes the slivers too, and with it this pass no
  // longer pays (the same mean, a worst tet as often worse as better, more
  // time: README, "The tricks of §3.6").
  bool sliver_removal = false;
  // After the extraction, improve the mesh beyond Delaunay: remove interior
  // edges whose tets are better re-triangulated (3-2 and larger flips), and
  // smooth the vertices (interior ones freely, surface ones on the input
  // surface; crease and corner vertices stay). Each change raises the mean
  // radius ratio and lowers no local minimum (README, "The tricks of
  // §3.6": no improvement). Then the
  // boundary's volume is fitted (surface vertices moved off the surface by
  // the chord gap of their triangles, so that a curved domain keeps its
  // volume) and the quality floor repairs the tets still below radius ratio
  // 0.25 or dihedral angle 12 degrees (README, "How it works"). false keeps
  // the Delaunay mesh.
  bool improvement = true;
  // Threads for the parallel passes: 0 = the hardware's (at most 8). The
  // mesh does not depend on it, bit for bit.
  int threads = 0;
  // Proceed on a self-intersecting input (at the user's own risk).
  bool allow_self_intersections = false;
  // Mesh an input that fails the validation (self-intersections, holes,
  // overlapping shells, non-manifold edges and vertices, inconsistent
  // orientation) as the solid where the generalized winding number of its
  // triangles is at least 1/2 (README, "Imperfect surfaces"). Triangles that
  // do not bound that solid are dropped, holes closed. A valid input is
  // meshed as without it, bit for bit. An input with no such solid (an
  // open sheet) is refused.
  bool repair = false;
  // Memory cap of the sizing grid, in nodes (about 20 bytes each while the
  // fast marching runs). The grid has about 8 nodes per vertex of the
  // budget (at least 48^3), never more than this.
  size_t max_grid_nodes = size_t(1) << 25;
  // The memory vtm::mesh may use, in bytes. A vertex count whose estimated
  // peak (about 4 KB per vertex, with the sizing grid and the input) is
  // above it is refused before anything is allocated for it:
  // Error(Usage) naming the memory it would need. The budget is checked at
  // the start, a count that follows from edge_length once the sizing field
  // gives it.
  size_t max_memory_bytes = default_max_memory();
  // Several materials (vtm::mesh on a list of surfaces): a target edge
  // length per material, index label - 1 (0 or missing: the automatic
  // field there), as `vtm mesh --size LABEL=H`. The budget N is for the
  // whole mesh: the materials without a size share what the sized ones
  // leave, and the field grades between them with the gradation K (1 when K
  // is 0). When every material has a size, the vertex count follows from
  // the sizes and N is ignored. Error(Usage) when the sized materials alone
  // would need more than N vertices, with edge_length or sizing, or with
  // more entries than materials.
  std::vector<double> material_edge_lengths;
  // A user sizing function (relative size at a point, > 0) in place of the
  // automatic field; gradation is then ignored.
  std::function<double(const double* p)> sizing;
  // Called with progress: at the start of each phase (and optimisation
  // iteration), and within the phases as polls (Progress::poll, at most
  // every 20 ms, from the calling thread) so that returning false stops the
  // run within a fraction of a second whatever it is doing: vtm::mesh then
  // throws Error with code Cancelled.
  std::function<bool(const struct Progress&)> progress;
};

// What vtm::mesh reports to the progress callback.
struct Progress {
  const char* phase =
      "";  // "surface", "sizing", "sampling", "optimise", "slivers", "extract", "improve"
  int iteration = 0;    // in "optimise": from 1
  int iterations = 0;   // the cap
  double max_move = 0;  // in "optimise": the largest move / target edge length
  // A poll within the phase (the fields above as last reported), asking
  // only whether to go on; false at the start of a phase or iteration.
  bool poll = false;
};

// Per material of a mesh with materials, what vtm::mesh reports.
struct MaterialInfo {
  int label = 0;
  double input_volume = 0;  // of its region in the input (enclosed minus embedded)
  size_t boundary_triangles = 0, interface_triangles = 0;  // of the input complex
};

// Figures of one run, for reports.
struct MeshInfo {
  std::vector<std::string> repairs;  // what was fixed in the input
  size_t crease_edges = 0, corners = 0;
  // Edges sharp between their two triangles (crease_edges of them are kept:
  // the others are not sharp at the mesh's scale, or short and isolated),
  // and that scale (the target edge length they were judged at).
  size_t crease_candidates = 0;
  double feature_scale = 0;
  // Of the dropped ones, those of creases running closer to a longer one
  // than the tets can follow (merged into it), and about the vertex budget
  // that would keep them all (0: none dropped).
  size_t crowded_creases = 0, crowded_keep_vertices = 0;
  size_t surface_samples = 0, crease_samples = 0;
  double lfs_min = 0, lfs_median = 0, lfs_max = 0;  // 0 when uniform (K = 0: not needed)
  int grid[3] = {0, 0, 0};                          // sizing grid nodes
  double edge_scale = 0;                            // target edge length = edge_scale * mu(x)
  int iterations = 0;                               // optimisation iterations run
  // The vertex count the optimisation ran with: the budget, or more when
  // parts thinner than the tets lost vertices and the mesh was made again
  // (budget_retries times) to keep the budget.
  size_t sites = 0;
  int budget_retries = 0;
  bool refinement = false;  // the refinement schedule was used (Options::refinement)
  // The optimisation's time split, summed over its iterations. On two
  // threads or more the Delaunay is built while the vertex updates are
  // computed, so the three add up to more than the optimisation's time.
  double seconds_delaunay = 0, seconds_quadrature = 0, seconds_update = 0;
  double last_move = 0;    // largest relative move of the last one
  int selective_from = 0;  // first selective iteration (0: none)
  size_t teleported = 0;   // vertices teleported, all rounds
  size_t captures_refused =
      0;  // interior vertices kept interior by capture_area, summed over iterations
  size_t late_captures = 0;  // interior vertices turned boundary in the final stage after balancing
  size_t vertex_updates = 0, sample_walks = 0;  // work done, summed over iterations
  size_t dropped_vertices = 0;   // unused after extraction (or peeled off by the quality floor)
  size_t refilled_vertices = 0;  // put back inside for the budget, at refinement sites
  size_t islands_dropped = 0;    // tiny pieces cut off thin parts, dropped by the extraction
  size_t slivers_before = 0, slivers_after = 0, sliver_moves = 0;  // sliver removal
  size_t improve_flips = 0, improve_moves = 0;  // mesh improvement: edge removals, vertex moves
  size_t volume_moves = 0;  // surface vertices moved off the surface by the chord gap (volume fit)
  // The quality floor after the improvement: tets below radius ratio 0.25
  // or dihedral angle 12 degrees before and after it, boundary slivers
  // peeled off, 2-3 and 3-2 flips, short edges collapsed, vertex moves of
  // their worst-tet smoothing, crease and corner vertices of bad tets that
  // gave up their feature.
  size_t bad_tets_before = 0, bad_tets_after = 0, peeled_tets = 0, floor_flips = 0,
         floor_collapses = 0, floor_moves = 0, features_released = 0;
  std::vector<std::pair<std::string, double>> seconds;  // per phase, in order
  // What the user should know about the result (the CLI prints them as
  // "warning: ..."): a volume more than 2% off the input's enclosed volume,
  // or connected pieces lost or split, with the budget that would mesh the
  // thin parts responsible.
  std::vector<std::string> warnings;
  // With several materials (vtm::mesh on a list of surfaces): one entry
  // per material, in label order; empty otherwise.
  std::vector<MaterialInfo> materials;
  size_t material_relabelled = 0;  // tets relabelled so that each material is a valid sub-mesh
};

// Meshes the domain bounded by a closed surface.
// Inputs:  surface  closed, manifold, non-self-intersecting triangles (any
//                   genus, several components, nested shells for voids);
//                   duplicate vertices, unreferenced vertices and wrongly
//                   oriented shells are repaired
//          options  see Options
// Output:  the tet mesh (positively oriented tets, boundary triangles
//          outward), and, if info is given, the figures of the run.
// Errors:  Error(BadInput) naming the first offending element of an invalid
//          surface, or for one whose triangles differ so much in size (a
//          wrong coordinate) that its local feature size would need more
//          than 5 million control samples; Error(Usage) for bad options or
//          a vertex count that would not fit in options.max_memory_bytes
//          (naming the memory it would need); Error(Cancelled) when the
//          progress callback returns false.
TetMesh mesh(const Surface& surface, const Options& options = {}, MeshInfo* info = nullptr);

// The same in the style of libigl, on Eigen matrices.
// Inputs:  V  #V by 3 surface vertex positions
//          F  #F by 3 triangle indices into V (0-based)
//          options, info  as above
// Outputs: TV  #TV by 3 tet mesh vertex positions
//          TT  #TT by 4 tet indices into TV, positively oriented
//          TF  #TF by 3 boundary triangles of the mesh, outward (may be
//              passed as nullptr when not wanted)
// Errors:  as above; Error(BadInput) when V or F has the wrong number of
//          columns or F an index out of range.
void mesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, Eigen::MatrixXd& TV,
          Eigen::MatrixXi& TT, Eigen::MatrixXi* TF = nullptr, const Options& options = {},
          MeshInfo* info = nullptr);

// ---- Several materials in one mesh -----------------------------------------
//
// Each material is a closed surface. A point belongs to the innermost
// surface that contains it (the one of smallest enclosed volume), so a
// surface inside another is a material embedded in it and the outer
// material is the region between them. Surfaces may touch: triangles
// with the same three vertex positions are one interface, shared by the two
// materials on its sides. Voids are closed surfaces whose inside (where it
// is innermost) is no material. Label of material i (0-based in the list):
// i + 1.
//
// The output's refs (TetMesh::tet_refs, triangle_refs):
//   tet_refs[t]       the label of the material of tet t (1, 2, ...);
//   triangle_refs[f]  boundary_ref(i) = i for a triangle of the outer
//                     boundary of material i (facing outside or a void),
//                     interface_ref(i, j) = 1000 i + j for one of the
//                     interface between materials i < j.
// mesh.triangles lists the boundary and every interface triangle, each
// once, oriented as a face of the tet of the larger label (its normal
// points toward the smaller label, outside being 0).
constexpr int kMaxMaterials = 999;
constexpr int boundary_ref(int label) { return label; }
constexpr int interface_ref(int i, int j) { return i < j ? 1000 * i + j : 1000 * j + i; }
// The two labels of a triangle ref (b = 0 for a boundary ref).
inline void ref_labels(int ref, int& a, int& b) {
  a = ref >= 1000 ? ref / 1000 : ref;
  b = ref >= 1000 ? ref % 1000 : 0;
}

// Meshes several materials in one go: every material's tets nearly
// regular, the interfaces conforming (each interface triangle is a face of
// one tet of each of its two materials), every material a valid sub-mesh
// (its boundary a closed 2-manifold).
// Inputs:  materials  closed surfaces, one material each (labels 1, 2, ...
//                     in this order); each is validated as vtm::mesh's
//                     surface is
//          voids      closed surfaces whose inside is removed (may be empty)
//          options    as for one surface; N is for the whole mesh, each
//                     material gets its share by the sizing field
// Output:  the mesh with tet_refs and triangle_refs as above; info's
//          materials, if given.
// Errors:  Error(BadInput) naming both surfaces and a triangle of each when
//          two surfaces cross, overlap without coinciding, or touch along
//          faces whose triangulations differ; as vtm::mesh otherwise.
//          With one material and no void the mesh is vtm::mesh's, bit for
//          bit, with tet_refs all 1 and triangle_refs all 1.
TetMesh mesh(const std::vector<Surface>& materials, const std::vector<Surface>& voids,
             const Options& options = {}, MeshInfo* info = nullptr);
TetMesh mesh(const std::vector<Surface>& materials, const Options& options = {},
             MeshInfo* info = nullptr);

// The same on Eigen matrices: materials[i] = (V, F) of material i + 1.
// Outputs: TV, TT as above, TL the label per tet (#TT), TF/TR (may be null)
//          the boundary and interface triangles and their refs.
void mesh(const std::vector<std::pair<Eigen::MatrixXd, Eigen::MatrixXi>>& materials,
          Eigen::MatrixXd& TV, Eigen::MatrixXi& TT, Eigen::VectorXi& TL,
          Eigen::MatrixXi* TF = nullptr, Eigen::VectorXi* TR = nullptr, const Options& options = {},
          MeshInfo* info = nullptr);

// The closed shells of a surface (its edge-connected pieces), each as a
// surface of its own, in the order of their first triangle (`vtm mesh
// --materials`: one multi-shell file, one material per shell).
std::vector<Surface> split_shells(const Surface& s);

// Writes a mesh; the format follows the extension of path (case-insensitive):
//   .mesh  Medit (MeshVersionFormatted 2), 1-based.
//   .vtk   VTK legacy ASCII unstructured grid (tets only, cell type 10) and
//   .vtu   VTK XML unstructured grid (ASCII arrays); both with the cell data
//          radius_ratio, min_dihedral (degrees) and region (tet_refs). With
//          several materials (tet_refs of two values or more) and
//          triangle_refs, the .vtu lists the triangles too (cells of type 5
//          after the tets, region their refs, radius_ratio and min_dihedral
//          those of the tet they are a facet of).
//   .msh   Gmsh MSH 4.1 ASCII (2.2 with WriteOptions::msh22): triangles and
//          tets, one entity per distinct ref, ref > 0 as physical tag, named
//          in $PhysicalNames after the ref scheme above: "material_<label>"
//          (tets), "boundary_<i>" and "interface_<i>_<j>" (triangles).
//   .ele   TetGen: path "out.ele" (or "out.node") writes out.node, out.ele
//          (tet_refs as the region attribute) and out.face (triangle_refs as
//          the boundary markers), 1-based.
// Coordinates are printed as %.17g (they read back bitwise equal); the
// triangles written are mesh.triangles (none when empty).
// Each file is written next to its destination under a temporary name and
// renamed when complete, so a failure never leaves a partial file in place.
// Throws Error (CannotCreate) when the file cannot be written (a full disk
// included), Usage for an unknown extension, BadInput for an index out of
// range, refs of the wrong size or a coordinate that is not finite,
// Cancelled when WriteOptions::cancelled says stop.
void write_mesh(const std::string& path, const TetMesh& mesh);

// Options of write_mesh.
struct WriteOptions {
  bool msh22 = false;  // .msh: write Gmsh MSH 2.2 ASCII instead of 4.1 ASCII
  // If set, called every few thousand lines (a few milliseconds apart);
  // returning true stops the write: the temporary file is removed, a file
  // already at path is left as it was, and write_mesh throws
  // Error(Cancelled). For interrupting a long write (Ctrl-C).
  std::function<bool()> cancelled;
};
// Throws Error(Usage) when write_mesh would refuse path's extension; lets a
// program check an output name before spending the meshing time.
void check_mesh_path(const std::string& path);

// write_mesh with options; the two-argument form uses WriteOptions().
void write_mesh(const std::string& path, const TetMesh& mesh, const WriteOptions& options);

// Reads a tetrahedral mesh written by vtm or by another mesher; the format
// follows the extension of path (case-insensitive), all ASCII:
//   .mesh  Medit: Vertices, Triangles, Tetrahedra (with refs)
//   .vtk   VTK legacy unstructured grid: tets (10) and triangles (5), refs
//          from the cell data as for .vtu (a SCALARS or FIELD array)
//   .vtu   VTK XML unstructured grid, one Piece, ASCII data arrays (as vtm
//          and meshio write them): tets (10) and triangles (5), refs from
//          the cell data array region, ref, medit:ref or gmsh:physical
//   .msh   Gmsh 2.2 or 4.1 (physical tags as refs; names are not read)
//   .ele / .node  TetGen
// Only tetrahedra and triangles are kept; vertices keep the file's order;
// the refs arrays are empty when every ref is 0. Nothing is validated
// beyond the syntax and the index ranges: see check_mesh.
// For TetGen, "base.ele" or "base.node" reads base.node, base.ele and, when
// it exists, base.face.
// Throws Error(Usage) for an unknown extension, Error(CannotOpen) when a
// file cannot be read, Error(BadInput) naming the file and line for
// malformed content (bad syntax, counts that do not fit in the file,
// indices out of range, coordinates that are not finite, binary files).
TetMesh read_mesh(const std::string& path);

// Validity of a mesh. Returns the problems found, one sentence each, empty
// when the mesh is valid; indices are 0-based as in TetMesh. Checked:
// array sizes; finite coordinates; vertex indices in range; every tet
// positively oriented (exact orient3d); no facet in more than two tets, and
// the two tets of an interior facet on opposite sides of it; the boundary
// (facets in exactly one tet) a closed 2-manifold: every boundary edge in
// exactly two boundary triangles, once in each direction, and the boundary
// triangles around every boundary vertex a single fan; every vertex used by a
// tet; when mesh.triangles is not empty, that it is the computed boundary
// (as a set of oriented triangles, each once); refs arrays of the right size.
// When tet_refs has two or more distinct values (several materials, see
// "Several materials in one mesh"), also: the own boundary of every
// material (the facets of exactly one of its tets within its sub-mesh) a
// closed 2-manifold as above, the problems naming the material; and, when
// mesh.triangles is not empty, that it is region_triangles (vtm/report/
// quality.h: the boundary and the interfaces, each interface triangle a
// face of the tet of the larger ref) instead of the boundary, and
// triangle_refs, when given, their refs (boundary_ref, interface_ref).
// At most max_per_kind messages of each kind are listed, then a count of the
// rest. When indices are out of range only the index problems are reported.
std::vector<std::string> check_mesh(const TetMesh& mesh, size_t max_per_kind = 10);

// Everything `vtm quality` reports about a mesh.
struct QualityReport {
  static constexpr int kRadiusRatioBins = 20;  // over [0, 1], 0.05 wide
  static constexpr int kDihedralBins = 18;     // over [0, 180] degrees, 10 wide
  static constexpr double kSliverRadiusRatio = 0.25;

  std::string name;  // shown in the title (e.g. the file name); may be empty
  size_t vertices = 0, tets = 0, boundary_triangles = 0;
  double volume = 0;  // sum of the signed tet volumes

  // Radius ratio over the tets. The last bin is closed: [0.95, 1].
  double radius_ratio_min = 0, radius_ratio_mean = 0;
  std::array<size_t, kRadiusRatioBins> radius_ratio_histogram{};
  size_t slivers = 0;  // tets with radius ratio < kSliverRadiusRatio

  // Dihedral angles: all six of every tet, so the histogram sums to 6 * tets.
  double dihedral_min = 0, dihedral_max = 0;
  std::array<size_t, kDihedralBins> dihedral_histogram{};

  size_t inverted = 0;                // tets with exact orient3d <= 0
  std::vector<std::string> problems;  // check_mesh; empty when valid
  // Remarks that do not make the mesh invalid: with
  // QualityOptions::triangles_must_be_boundary false, how the listed
  // triangles differ from the boundary of the tets.
  std::vector<std::string> notes;

  // Per material (tet_refs), in label order, when tet_refs has a value
  // other than 0; empty otherwise. Printed (a table "Materials", the JSON
  // array "materials") only when there are two or more.
  struct RegionQuality {
    int label = 0;
    size_t tets = 0;
    double volume = 0, radius_ratio_min = 0, radius_ratio_mean = 0, dihedral_min = 0;
    size_t slivers = 0;  // radius ratio < kSliverRadiusRatio
  };
  std::vector<RegionQuality> regions;

  // Distance between the mesh boundary and the input surface, in percent of
  // the diagonal of the input's bounding box (see quality_report).
  bool has_surface_distance = false;
  double distance_mean_percent = 0, distance_max_percent = 0;

  // Phases timed by the caller, in the order added: printed as a "time"
  // section and as the JSON object "time": {"phase": seconds, ...}.
  std::vector<std::pair<std::string, double>> times;
  void add_time(const std::string& phase, double seconds) { times.emplace_back(phase, seconds); }
};

// Computes the report of a mesh: counts, shape statistics (also per
// material: regions), check_mesh, and, when input is given (a non-empty
// surface), the surface distance. The
// distance is symmetric and sampled: the 7 points (corners, edge midpoints,
// centroid) of every boundary triangle of the mesh are measured to the input
// and those of every input triangle to the mesh boundary; the mean is the
// area-weighted mean over both directions pooled (the 7 samples weighted
// 1/20, 2/15, 9/20, a rule exact for cubic integrands), the max the largest
// sample (the Hausdorff distance, sampled). Geometry is skipped when
// check_mesh finds indices out of range. Throws Error(BadInput) when the
// input surface has an index out of range.
QualityReport quality_report(const TetMesh& mesh, const Surface* input = nullptr);

// Options of quality_report.
struct QualityOptions {
  // true (vtm's own meshes): mesh.triangles, when not empty, must be exactly
  // the boundary of the tets, as check_mesh requires. false (meshes from
  // other programs, whose files list surface triangles with their own
  // orientation or on internal interfaces too): only the tets decide
  // validity, and the differences between the listed triangles and the
  // boundary go to QualityReport::notes.
  bool triangles_must_be_boundary = true;
};
// quality_report with options; the two-argument form uses QualityOptions().
QualityReport quality_report(const TetMesh& mesh, const Surface* input,
                             const QualityOptions& options);

}  // namespace vtm
