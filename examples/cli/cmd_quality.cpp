// `vtm quality MESH [--surface SURFACE] [--json] [-q]`: the quality figures
// and the validity of an existing tet mesh (Medit .mesh, VTK .vtk / .vtu, Gmsh .msh
// 4.1 or 2.2, TetGen .ele/.node), in the same report as `vtm mesh` prints,
// so meshes of different meshers can be compared.
//
// Exit codes: 0 the mesh is valid; 65 the file is malformed or the mesh is
// invalid (inverted tets, a facet in three tets, a non-manifold boundary,
// unused vertices); 66 a file cannot be read; 64 usage (also an unknown
// extension).
#include <cstdio>
#include <string>

#include "../../vtm/io/io_read_mesh.h"
#include "../../vtm/report/quality.h"
#include "cli.h"

namespace vtm_cli {

namespace {

const char* kQualityHelp =
    "usage: vtm quality MESH [--surface SURFACE] [--json] [-q]\n"
    "                        [--histogram FILE.svg [--compare OTHER]] [--cutaway FILE.svg]\n"
    "\n"
    "Prints the quality figures and the validity of a tetrahedral mesh: counts,\n"
    "radius ratio (3 inradius / circumradius) min / mean and histogram, dihedral\n"
    "angles min / max and histogram, slivers, and every validity problem\n"
    "(orientation, facets in more than two tets, non-manifold boundary, unused\n"
    "vertices). Triangles listed in the file that are not exactly the outward\n"
    "boundary are noted, not counted as invalid (other meshers list surface\n"
    "triangles with their own orientation).\n"
    "With several materials (tet refs), the figures of each material too, and\n"
    "each material's own boundary must be a closed manifold; the listed triangles\n"
    "are compared with the boundary and the interfaces between materials.\n"
    "\n"
    "  MESH                 .mesh (Medit), .vtk (VTK legacy ASCII), .vtu (VTK XML,\n"
    "                       ASCII arrays), .msh (Gmsh 4.1 or 2.2 ASCII), .ele or\n"
    "                       .node (TetGen, with .face if any)\n"
    "  --surface SURFACE    also measure the distance between the mesh boundary and\n"
    "                       this surface (OFF, OBJ, STL, PLY), in % of its bounding-\n"
    "                       box diagonal\n"
    "  --json               print the report as one JSON object instead\n"
    "  -q, --quiet          print no report; the exit code tells validity\n"
    "  --compare OTHER      with --histogram: overlay the histograms of the mesh\n"
    "                       OTHER (any format above), e.g. of another mesher\n"
    "\n"
    "exit codes: 0 valid, 65 malformed file or invalid mesh, 66 cannot read a\n"
    "            file, 64 usage\n";

}  // namespace

int run_quality(Args& args) {
  std::string mesh_path, surface_path, compare_path;
  Pictures pictures;
  bool json = false, quiet = false, have_surface = false;
  while (!args.done()) {
    const std::string a = args.next();
    if (a == "-h" || a == "--help") {
      std::fputs(kQualityHelp, stdout);
      std::fputs(kPicturesHelp, stdout);
      return kOk;
    } else if (a == "--surface") {
      surface_path = args.value(a);
      have_surface = true;
    } else if (a == "--json") {
      json = true;
    } else if (a == "-q" || a == "--quiet") {
      quiet = true;
    } else if (a == "--compare") {
      compare_path = args.value(a);
      if (compare_path.empty()) throw UsageError{"quality: --compare needs a file name"};
    } else if (parse_picture_option(a, args, pictures)) {
    } else if (a.size() > 1 && a[0] == '-') {
      throw UsageError{"quality: unknown option " + a};
    } else if (mesh_path.empty()) {
      mesh_path = a;
    } else {
      throw UsageError{"quality: one mesh file only (got " + mesh_path + " and " + a + ")"};
    }
  }
  if (mesh_path.empty()) throw UsageError{"quality: no mesh file given"};
  if (have_surface && surface_path.empty())
    throw UsageError{"quality: --surface needs a file name"};
  check_pictures("quality", pictures);
  if (!compare_path.empty() && pictures.histogram.empty())
    throw UsageError{"quality: --compare needs --histogram FILE.svg"};

  const double t0 = now_seconds();
  const vtm::TetMesh mesh = vtm::read_mesh(mesh_path);
  const double t1 = now_seconds();
  vtm::Surface surface;
  if (have_surface) {
    surface = vtm::read_surface(surface_path);
    if (surface.num_triangles() == 0)
      throw vtm::Error(vtm::Error::Code::BadInput, surface_path + ": the surface has no triangles");
  }
  const double t2 = now_seconds();
  vtm::QualityOptions options;
  options.triangles_must_be_boundary = false;
  vtm::QualityReport report = vtm::quality_report(mesh, have_surface ? &surface : nullptr, options);
  const double t3 = now_seconds();
  report.name = mesh_path;
  report.add_time("read mesh", t1 - t0);
  if (have_surface) report.add_time("read surface", t2 - t1);
  report.add_time("quality", t3 - t2);

  if (!quiet) {
    if (json)
      std::fputs(vtm::quality_report_json(report).c_str(), stdout);
    else
      vtm::print_quality_report(stdout, report);
    std::fflush(stdout);
  }
  if (pictures.any()) {
    vtm::QualityReport other;
    if (!compare_path.empty()) {
      other = vtm::quality_report(vtm::read_mesh(compare_path), nullptr, options);
      other.name = compare_path;
    }
    write_pictures(pictures, mesh, report, compare_path.empty() ? nullptr : &other);
  }
  if (report.problems.empty()) return kOk;
  std::fprintf(stderr, "vtm: %s: the mesh is invalid%s\n", mesh_path.c_str(),
               quiet ? ":" : " (its problems are listed in the report)");
  if (quiet)
    for (const std::string& p : report.problems) std::fprintf(stderr, "  - %s\n", p.c_str());
  return kDataErr;
}

}  // namespace vtm_cli
