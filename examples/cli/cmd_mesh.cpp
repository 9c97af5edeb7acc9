// `vtm mesh SURFACE -o OUT [options]`: the variational tetrahedral mesh of
// the domain bounded by a closed surface, with a report in the manner of
// TetGen -V and Gmsh (counts, quality histograms, surface distance, time).
// `vtm mesh A B ... [--void V] [--materials]`: several materials in one
// mesh (vtm.h, "Several materials in one mesh"), one per file or, with
// --materials, one per closed shell of one file, and the report per
// material.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "../../vtm/domain/materials.h"
#include "../../vtm/io/atomic_file.h"
#include "../../vtm/report/quality.h"
#include "cli.h"
#include "interrupt.h"

namespace vtm_cli {

namespace {

const char* kMeshHelp =
    "usage: vtm mesh SURFACE -o OUT [options]\n"
    "       vtm mesh MATERIAL1 MATERIAL2 ... [--void V ...] -o OUT [options]\n"
    "       vtm mesh --materials SHELLS [--void V ...] -o OUT [options]\n"
    "\n"
    "Meshes the domain bounded by SURFACE (OFF, OBJ, STL, PLY: closed, manifold,\n"
    "any genus, several components, voids) with nearly regular tetrahedra.\n"
    "\n"
    "Several materials in one mesh: each input file is one material, labelled 1, 2,\n"
    "3, ... in command-line order (the tet refs of the output; triangle refs are\n"
    "the label i on the outer boundary of material i, 1000 i + j on the interface\n"
    "between materials i < j). A surface inside another is a material embedded in\n"
    "it; surfaces may touch where their triangles coincide, never cross. The\n"
    "report adds the tets and volume of each material.\n"
    "  --materials            one input file, each of its closed shells a material\n"
    "                         (labels in the order of the shells in the file)\n"
    "  --void V               remove the inside of the closed surface V from the\n"
    "                         materials (repeatable)\n"
    "  --size LABEL=H         the target edge length H inside material LABEL\n"
    "                         (repeatable); the others share what is left of -n,\n"
    "                         and with every material sized the count follows\n"
    "\n"
    "  -o, --output OUT       .mesh (Medit), .vtk, .vtu, .msh (Gmsh 4.1), .ele or .node\n"
    "                         (TetGen .node/.ele/.face)\n"
    "  -n, --vertices N       the vertex budget (default 1000)\n"
    "  -l, --edge-length H    the edge length where the sizing is finest; the vertex\n"
    "                         count follows (instead of -n)\n"
    "  -k, --gradation K      sizing gradation: 0 uniform, larger grows faster away\n"
    "                         from the boundary (default 1)\n"
    "  --feature-angle A      crease angle threshold in degrees (default 20), between an\n"
    "                         edge's two triangles and at the mesh's scale\n"
    "  --no-features          no creases or corners\n"
    "  --iterations I         optimisation iteration cap (default 40)\n"
    "  --tolerance T          stop when no vertex moves more than T * size (1e-3)\n"
    "  --seed S               seed of the random choices (default 1)\n"
    "  --refinement           use the refinement schedule (default: only when the\n"
    "                         surface has creases or corners)\n"
    "  --no-refinement        all vertices from the start (no refinement schedule)\n"
    "  --selective M          selective updates once 90% of the moves are below\n"
    "                         M edge lengths (e.g. 0.02; default 0: off)\n"
    "  --teleport-every P     teleport vertices to the worst interior tets every\n"
    "                         P iterations (default 0: off)\n"
    "  --capture-area A       an interior vertex becomes a boundary vertex only if\n"
    "                         its share of the surface is at least A of a typical\n"
    "                         boundary vertex's (default 0.1; 0: the paper's rule)\n"
    "  --over-relaxation W    interior vertices move W times their ODT step in the\n"
    "                         first 75% of the iterations (default 1.2; 1: the\n"
    "                         paper's update)\n"
    "  --sliver-removal       move the vertices of slivers before the extraction\n"
    "                         (default: off; the improvement removes them)\n"
    "  --no-sliver-removal    the default\n"
    "  --no-improvement       keep the extracted Delaunay mesh (no flips and\n"
    "                         smoothing after the extraction)\n"
    "  --threads T            threads of the parallel passes (default 0: all\n"
    "                         cores, at most 8; the mesh does not depend on it)\n"
    "  --max-grid-nodes M     memory cap of the sizing grid (default 33554432 nodes)\n"
    "  --max-memory GB        refuse a vertex count whose estimated memory (about\n"
    "                         4 KB per vertex) exceeds GB (default: 80% of RAM)\n"
    "  --allow-self-intersections\n"
    "                         mesh a self-intersecting surface at your own risk\n"
    "  --repair               mesh an imperfect surface (holes, self-intersections,\n"
    "                         overlapping shells, non-manifold bits) as the solid where\n"
    "                         its winding number is at least 1/2 (one input\n"
    "                         surface only, not with several materials yet)\n"
    "  --msh22                write Gmsh MSH 2.2 instead of 4.1\n"
    "  --json FILE            also write the report as JSON ('-' for stdout)\n"
    "  -q, --quiet            no report;  -v, --verbose  more detail\n";

bool is_terminal(FILE* f) { return isatty(fileno(f)) != 0; }

// The library options of a run with its progress callback: always one (it
// is how a signal stops the library), printing the progress line on a
// terminal and the phases with -v.
vtm::Options run_options(const MeshRun& run) {
  vtm::Options options = run.options;
  const bool progress_line = !run.quiet && is_terminal(stderr);
  const bool verbose = run.verbose;
  options.progress = [](const vtm::Progress&) { return !interrupted(); };
  if (progress_line || verbose) {
    options.progress = [progress_line, verbose](const vtm::Progress& p) {
      if (interrupted()) return false;
      if (p.poll) return true;
      if (std::strcmp(p.phase, "optimise") == 0) {
        if (progress_line)
          std::fprintf(stderr, "\r  optimise: iteration %d / %d, max move %.2e  ", p.iteration,
                       p.iterations, p.max_move);
        else
          std::fprintf(stderr, "  optimise: iteration %d / %d, max move %.2e\n", p.iteration,
                       p.iterations, p.max_move);
      } else if (verbose) {
        std::fprintf(stderr, "%s%s...\n", progress_line ? "\r" : "", p.phase);
      }
      return true;
    };
  }
  return options;
}

// Clears the progress line, if one was drawn.
void end_progress_line(const MeshRun& run) {
  if (!run.quiet && is_terminal(stderr)) std::fprintf(stderr, "\r%60s\r", "");
}

// The inputs of a run with materials, and their names for the report and
// for errors: materials[i] is label i + 1.
struct MaterialInputs {
  std::vector<vtm::Surface> materials, voids;
  std::vector<std::string> material_names, void_names;

  // "material 1 = A.off, material 2 = B.off, void 1 = V.off".
  std::string legend() const {
    std::string s;
    for (size_t i = 0; i < material_names.size(); ++i)
      s += (s.empty() ? "material " : ", material ") + std::to_string(i + 1) + " = " +
           material_names[i];
    for (size_t i = 0; i < void_names.size(); ++i)
      s += ", void " + std::to_string(i + 1) + " = " + void_names[i];
    return s;
  }
};

// What the report says of one material: its tets and their volume in the
// mesh, next to its region's volume in the input.
struct MaterialRow {
  int label = 0;
  size_t tets = 0;
  double volume = 0, input_volume = 0;
};

std::vector<MaterialRow> material_rows(const vtm::TetMesh& mesh, const vtm::MeshInfo& info) {
  // info.materials is in label order, from 1.
  size_t labels = info.materials.size();
  for (int label : mesh.tet_refs) labels = std::max(labels, size_t(std::max(label, 0)));
  std::vector<MaterialRow> rows(labels);
  for (size_t i = 0; i < rows.size(); ++i) {
    rows[i].label = int(i + 1);
    if (i < info.materials.size()) rows[i].input_volume = info.materials[i].input_volume;
  }
  for (size_t t = 0; t < mesh.num_tets() && t < mesh.tet_refs.size(); ++t) {
    const int label = mesh.tet_refs[t];
    if (label < 1) continue;
    const uint32_t* v = &mesh.tets[4 * t];
    MaterialRow& row = rows[size_t(label) - 1];
    ++row.tets;
    row.volume += vtm::tet_volume(&mesh.points[3 * size_t(v[0])], &mesh.points[3 * size_t(v[1])],
                                  &mesh.points[3 * size_t(v[2])], &mesh.points[3 * size_t(v[3])]);
  }
  return rows;
}

// The outer boundary of the materials (their complex's triangles with a
// side outside or in a void), the surface the mesh's boundary is measured
// against.
vtm::Surface outer_boundary(const MaterialInputs& in, int threads) {
  vtm::MaterialComplex complex = vtm::build_material_complex(in.materials, in.voids, threads);
  vtm::Surface outer = std::move(complex.surface);
  outer.triangles.resize(3 * complex.boundary_triangles);
  return outer;
}

// Writes run.output, prints the warnings and the report, writes the JSON and
// the pictures; returns the exit code (70 if the mesh is not valid). input:
// the surface meshed, or materials (then the surface distance is that of
// the mesh's boundary to their outer boundary).
int write_and_report(const vtm::TetMesh& mesh, const vtm::MeshInfo& info, const vtm::Surface* input,
                     const MaterialInputs* materials, const std::string& name, const MeshRun& run,
                     const vtm::Options& options) {
  double t_write = 0;
  if (!run.output.empty()) {
    const double t1 = now_seconds();
    vtm::WriteOptions w;
    w.msh22 = run.msh22;
    w.cancelled = interrupted;
    const Cancellable scope;
    vtm::write_mesh(run.output, mesh, w);
    t_write = now_seconds() - t1;
  }
  for (const std::string& w : info.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (run.quiet && run.json.empty() && !run.pictures.any()) return kOk;

  std::vector<MaterialRow> rows;
  vtm::Surface outer;
  if (materials) {
    rows = material_rows(mesh, info);
    outer = outer_boundary(*materials, options.threads);
    input = &outer;
  }

  vtm::QualityReport report = vtm::quality_report(mesh, input);
  report.name = name;
  for (const auto& [phase, seconds] : info.seconds) report.add_time(phase, seconds);
  if (!run.output.empty()) report.add_time("write", t_write);
  if (!run.quiet) {
    std::printf("vtm %s mesh: %s -> %s\n", vtm::version(), name.c_str(),
                run.output.empty() ? "(not written)" : run.output.c_str());
    for (const std::string& r : info.repairs) std::printf("  input repair: %s\n", r.c_str());
    for (const MaterialRow& row : rows) {
      const size_t i = size_t(row.label) - 1;
      std::printf("  material %-7d %zu tets, volume %.6g (input %.6g", row.label, row.tets,
                  row.volume, row.input_volume);
      if (row.input_volume > 0)
        std::printf(", %+.2f%%", 100.0 * (row.volume - row.input_volume) / row.input_volume);
      std::printf(")%s%s\n", i < materials->material_names.size() ? ": " : "",
                  i < materials->material_names.size() ? materials->material_names[i].c_str() : "");
    }
    if (info.material_relabelled)
      std::printf(
          "  labels           %zu tets relabelled so that every material is a valid "
          "sub-mesh\n",
          info.material_relabelled);
    std::printf("  features         %zu crease edges, %zu corners", info.crease_edges,
                info.corners);
    if (info.crease_candidates > info.crease_edges)
      std::printf(
          " (%zu more sharp edges dropped: not sharp at the scale %.3g, or short and isolated)",
          info.crease_candidates - info.crease_edges, info.feature_scale);
    std::printf("\n");
    if (info.crowded_creases)
      std::printf(
          "  crowded creases  %zu crease edges closer to a longer crease than the tets can follow, "
          "merged into it (about %zu vertices would keep them)\n",
          info.crowded_creases, info.crowded_keep_vertices);
    std::printf("  quadrature       %zu surface, %zu crease samples\n", info.surface_samples,
                info.crease_samples);
    std::printf("  sizing grid      %d x %d x %d, lfs %.3g .. %.3g (median %.3g)\n", info.grid[0],
                info.grid[1], info.grid[2], info.lfs_min, info.lfs_max, info.lfs_median);
    std::printf("  optimisation     %d iterations (last max move %.2e of the edge length)",
                info.iterations, info.last_move);
    if (options.over_relaxation != 1.0) std::printf(", over-relaxed %g", options.over_relaxation);
    std::printf("\n");
    if (info.slivers_before)
      std::printf("  sliver removal   %zu tets below radius ratio 0.4 -> %zu, %zu vertex moves\n",
                  info.slivers_before, info.slivers_after, info.sliver_moves);
    if (info.improve_flips || info.improve_moves)
      std::printf("  improvement      %zu edge removals, %zu vertex moves\n", info.improve_flips,
                  info.improve_moves);
    if (run.verbose) {
      std::printf("    split          Delaunay %.3f s, quadrature %.3f s, updates %.3f s\n",
                  info.seconds_delaunay, info.seconds_quadrature, info.seconds_update);
      std::printf("    captures       %zu refused by the capture threshold, %zu after balancing\n",
                  info.captures_refused, info.late_captures);
    }
    if (info.selective_from)
      std::printf("  selective        from iteration %d (%zu vertex updates in all)\n",
                  info.selective_from, info.vertex_updates);
    if (info.teleported)
      std::printf("  teleportation    %zu vertices moved to bad interior tets\n", info.teleported);
    if (info.bad_tets_before)
      std::printf(
          "  quality floor    %zu bad tets (radius ratio < 0.25 or dihedral < 12 degrees) -> %zu: "
          "%zu peeled off the boundary, %zu flips, %zu edge collapses, %zu vertex moves, %zu "
          "crease "
          "or corner vertices released\n",
          info.bad_tets_before, info.bad_tets_after, info.peeled_tets, info.floor_flips,
          info.floor_collapses, info.floor_moves, info.features_released);
    if (info.budget_retries)
      std::printf(
          "  budget           made again %d time(s) to keep the budget: %zu sites for the mesh "
          "kept "
          "(thin parts lose vertices)\n",
          info.budget_retries, info.sites);
    if (info.dropped_vertices || info.refilled_vertices || info.islands_dropped)
      std::printf(
          "  extraction       %zu vertices left outside the mesh were dropped (%zu put back inside "
          "before), %zu small pieces cut off thin parts dropped\n",
          info.dropped_vertices, info.refilled_vertices, info.islands_dropped);
    print_quality_report(stdout, report);
  }
  if (!run.json.empty()) {
    std::string json = quality_report_json(report);
    // The mesher's own figures, after the report's keys.
    const size_t close = json.rfind('}');
    char extra[256];
    std::snprintf(
        extra, sizeof extra,
        ", \"features\": {\"crease_edges\": %zu, \"corners\": %zu, \"crease_candidates\": %zu, "
        "\"scale\": %.17g}, \"dropped_vertices\": %zu, \"edge_scale\": %.17g",
        info.crease_edges, info.corners, info.crease_candidates, info.feature_scale,
        info.dropped_vertices, info.edge_scale);
    std::string warnings = ", \"warnings\": [";
    for (size_t i = 0; i < info.warnings.size(); ++i)
      warnings +=
          (i ? ", \"" : "\"") + info.warnings[i] + "\"";  // plain text: no quotes or backslashes
    warnings += "]";
    if (materials) {  // per material, in label order
      warnings += ", \"materials\": [";
      for (size_t i = 0; i < rows.size(); ++i) {
        char row[160];
        std::snprintf(row, sizeof row,
                      "%s{\"label\": %d, \"tets\": %zu, \"volume\": %.17g, "
                      "\"input_volume\": %.17g}",
                      i ? ", " : "", rows[i].label, rows[i].tets, rows[i].volume,
                      rows[i].input_volume);
        warnings += row;
      }
      warnings += "]";
    }
    if (close != std::string::npos) json.insert(close, extra + warnings);
    if (run.json == "-") {
      std::fputs(json.c_str(), stdout);
    } else {
      const Cancellable scope;
      vtm::AtomicFile file(run.json);
      std::fputs(json.c_str(), file.stream());
      file.commit();
    }
  }
  {
    const Cancellable scope;
    write_pictures(run.pictures, mesh, report);
  }
  return report.problems.empty() ? kOk : kSoftware;
}

// Meshes the materials and reports; a refusal of the inputs (BadInput) is
// told with the files the labels stand for.
int mesh_materials_and_report(const MaterialInputs& in, const std::string& name,
                              const MeshRun& run) {
  install_interrupt_handlers();
  const vtm::Options options = run_options(run);
  vtm::MeshInfo info;
  vtm::TetMesh mesh;
  try {
    const Cancellable scope;
    mesh = vtm::mesh(in.materials, in.voids, options, &info);
  } catch (const vtm::Error& e) {
    end_progress_line(run);
    if (e.code() != vtm::Error::Code::BadInput) throw;
    throw vtm::Error(e.code(), std::string(e.what()) + " (" + in.legend() + ")");
  }
  end_progress_line(run);
  return write_and_report(mesh, info, nullptr, &in, name, run, options);
}

// The inputs of `vtm mesh` with materials: one file per material, or with
// --materials the closed shells of one file; the voids.
MaterialInputs read_material_inputs(const std::vector<std::string>& inputs, bool shells,
                                    const std::vector<std::string>& voids) {
  MaterialInputs in;
  if (shells) {
    in.materials = vtm::split_shells(vtm::read_surface(inputs[0]));
    for (size_t i = 0; i < in.materials.size(); ++i)
      in.material_names.push_back(inputs[0] + " shell " + std::to_string(i + 1));
  } else {
    for (const std::string& path : inputs) {
      in.materials.push_back(vtm::read_surface(path));
      in.material_names.push_back(path);
    }
  }
  for (const std::string& path : voids) {
    in.voids.push_back(vtm::read_surface(path));
    in.void_names.push_back(path);
  }
  return in;
}

}  // namespace

int mesh_and_report(const vtm::Surface& surface, const std::string& name, const MeshRun& run) {
  install_interrupt_handlers();
  const vtm::Options options = run_options(run);
  vtm::MeshInfo info;
  vtm::TetMesh mesh;
  {
    const Cancellable scope;
    mesh = vtm::mesh(surface, options, &info);
  }
  end_progress_line(run);
  return write_and_report(mesh, info, &surface, nullptr, name, run, options);
}

int run_mesh(Args& args) {
  std::vector<std::string> inputs, voids;
  bool shells = false;
  MeshRun run;
  while (!args.done()) {
    const std::string a = args.next();
    if (a == "-h" || a == "--help") {
      std::fputs(kMeshHelp, stdout);
      std::fputs(kPicturesHelp, stdout);
      return kOk;
    } else if (a == "-o" || a == "--output") {
      run.output = args.value(a);
    } else if (a == "--materials") {
      shells = true;
    } else if (a == "--void") {
      voids.push_back(args.value(a));
    } else if (a == "--size") {
      const std::string v = args.value(a);
      const size_t eq = v.find('=');
      char* end = nullptr;
      const long label = eq == std::string::npos ? 0 : std::strtol(v.c_str(), &end, 10);
      const double h = eq == std::string::npos ? 0 : std::strtod(v.c_str() + eq + 1, nullptr);
      if (eq == std::string::npos || end != v.c_str() + eq || label < 1 ||
          label > vtm::kMaxMaterials || !(h > 0) || !std::isfinite(h))
        throw UsageError{
            "--size wants LABEL=H, a material label >= 1 and an edge length > 0, "
            "not '" +
            v + "'"};
      std::vector<double>& sizes = run.options.material_edge_lengths;
      if (sizes.size() < size_t(label)) sizes.resize(size_t(label), 0.0);
      sizes[size_t(label - 1)] = h;
    } else if (a == "-n" || a == "--vertices") {
      run.options.vertices = size_t(args.integer(a, 4, 2000000000LL));
    } else if (a == "-l" || a == "--edge-length") {
      run.options.edge_length = args.number(a);
      if (!(run.options.edge_length > 0)) throw UsageError{a + " must be > 0"};
    } else if (a == "-k" || a == "--gradation") {
      run.options.gradation = args.number(a);
      if (!(run.options.gradation >= 0)) throw UsageError{a + " must be >= 0"};
    } else if (a == "--feature-angle") {
      run.options.feature_angle = args.number(a);
      if (!(run.options.feature_angle >= 0 && run.options.feature_angle < 180))
        throw UsageError{a + " must be in [0, 180)"};
    } else if (a == "--no-features") {
      run.options.feature_angle = 0;
    } else if (a == "--iterations") {
      run.options.iterations = int(args.integer(a, 0, 100000));
    } else if (a == "--tolerance") {
      run.options.tolerance = args.number(a);
      if (!(run.options.tolerance >= 0)) throw UsageError{a + " must be >= 0"};
    } else if (a == "--max-grid-nodes") {
      run.options.max_grid_nodes = size_t(args.integer(a, 64, 2000000000LL));
    } else if (a == "--max-memory") {
      const double gb = args.number(a);
      if (!(gb > 0 && gb < 1e9)) throw UsageError{a + " must be a number of GB in (0, 1e9)"};
      run.options.max_memory_bytes = size_t(gb * 1e9);
    } else if (a == "--refinement") {
      run.options.refinement = vtm::Options::Refinement::always;
    } else if (a == "--no-refinement") {
      run.options.refinement = vtm::Options::Refinement::never;
    } else if (a == "--selective") {
      run.options.selective_move = args.number(a);
      if (!(run.options.selective_move >= 0)) throw UsageError{a + " must be >= 0"};
    } else if (a == "--capture-area") {
      run.options.capture_area = args.number(a);
      if (!(run.options.capture_area >= 0)) throw UsageError{a + " must be >= 0"};
    } else if (a == "--over-relaxation") {
      run.options.over_relaxation = args.number(a);
      if (!(run.options.over_relaxation > 0 && run.options.over_relaxation < 2))
        throw UsageError{a + " must be in (0, 2)"};
    } else if (a == "--teleport-every") {
      run.options.teleport_every = int(args.integer(a, 0, 100000));
    } else if (a == "--sliver-removal") {
      run.options.sliver_removal = true;
    } else if (a == "--no-sliver-removal") {
      run.options.sliver_removal = false;
    } else if (a == "--no-improvement") {
      run.options.improvement = false;
    } else if (a == "--threads") {
      run.options.threads = int(args.integer(a, 0, 64));
    } else if (a == "--seed") {
      run.options.seed = uint64_t(args.integer(a, 0, INT64_MAX));
    } else if (a == "--allow-self-intersections") {
      run.options.allow_self_intersections = true;
    } else if (a == "--repair") {
      run.options.repair = true;
    } else if (a == "--msh22") {
      run.msh22 = true;
    } else if (a == "--json") {
      run.json = args.value(a);
    } else if (a == "-q" || a == "--quiet") {
      run.quiet = true;
    } else if (a == "-v" || a == "--verbose") {
      run.verbose = true;
    } else if (parse_picture_option(a, args, run.pictures)) {
    } else if (!a.empty() && a[0] == '-' && a != "-") {
      throw UsageError{"mesh: unknown option '" + a + "'"};
    } else {
      inputs.push_back(a);
    }
  }
  if (inputs.empty()) throw UsageError{"mesh: no input surface"};
  if (shells && inputs.size() > 1)
    throw UsageError{"mesh: --materials takes one input file (its shells are the materials), not " +
                     std::to_string(inputs.size())};
  const bool with_materials =
      inputs.size() > 1 || shells || !voids.empty() || !run.options.material_edge_lengths.empty();
  if (with_materials && run.options.repair)
    throw UsageError{
        "mesh: --repair works on one input surface, not yet with several materials"
        " or --void"};
  if (run.output.empty() && run.json.empty() && !run.pictures.any())
    throw UsageError{"mesh: no output: give -o OUT (and/or --json FILE)"};
  check_pictures("mesh", run.pictures);
  if (!run.output.empty()) vtm::check_mesh_path(run.output);
  if (!with_materials) {
    const vtm::Surface surface = vtm::read_surface(inputs[0]);
    return mesh_and_report(surface, inputs[0], run);
  }
  std::string name;
  for (const std::string& path : inputs) name += (name.empty() ? "" : " + ") + path;
  if (shells) name = "shells of " + name;
  for (const std::string& path : voids) name += " - " + path;
  return mesh_materials_and_report(read_material_inputs(inputs, shells, voids), name, run);
}

}  // namespace vtm_cli
