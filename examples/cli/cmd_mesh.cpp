// `vtm mesh SURFACE -o OUT [options]`: the variational tetrahedral mesh of
// the domain bounded by a closed surface, with a report in the manner of
// TetGen -V and Gmsh (counts, quality histograms, surface distance, time).
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "../../vtm/io/atomic_file.h"
#include "../../vtm/report/quality.h"
#include "cli.h"
#include "interrupt.h"

namespace vtm_cli {

namespace {

const char* kMeshHelp =
    "usage: vtm mesh SURFACE -o OUT [options]\n"
    "\n"
    "Meshes the domain bounded by SURFACE (OFF, OBJ, STL, PLY: closed, manifold,\n"
    "any genus, several components, voids) with nearly regular tetrahedra.\n"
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
    "                         its winding number is at least 1/2\n"
    "  --msh22                write Gmsh MSH 2.2 instead of 4.1\n"
    "  --json FILE            also write the report as JSON ('-' for stdout)\n"
    "  -q, --quiet            no report;  -v, --verbose  more detail\n";

bool is_terminal(FILE* f) { return isatty(fileno(f)) != 0; }

}  // namespace

int mesh_and_report(const vtm::Surface& surface, const std::string& name, const MeshRun& run) {
  install_interrupt_handlers();
  vtm::Options options = run.options;
  const bool progress_line = !run.quiet && is_terminal(stderr);
  // Always a callback: it is how a signal stops the library.
  options.progress = [](const vtm::Progress&) { return !interrupted(); };
  if (progress_line || run.verbose) {
    options.progress = [&](const vtm::Progress& p) {
      if (interrupted()) return false;
      if (p.poll) return true;
      if (std::strcmp(p.phase, "optimise") == 0) {
        if (progress_line)
          std::fprintf(stderr, "\r  optimise: iteration %d / %d, max move %.2e  ", p.iteration,
                       p.iterations, p.max_move);
        else
          std::fprintf(stderr, "  optimise: iteration %d / %d, max move %.2e\n", p.iteration,
                       p.iterations, p.max_move);
      } else if (run.verbose) {
        std::fprintf(stderr, "%s%s...\n", progress_line ? "\r" : "", p.phase);
      }
      return true;
    };
  }
  vtm::MeshInfo info;
  vtm::TetMesh mesh;
  {
    const Cancellable scope;
    mesh = vtm::mesh(surface, options, &info);
  }
  if (progress_line) std::fprintf(stderr, "\r%60s\r", "");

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

  vtm::QualityReport report = vtm::quality_report(mesh, &surface);
  report.name = name;
  for (const auto& [phase, seconds] : info.seconds) report.add_time(phase, seconds);
  if (!run.output.empty()) report.add_time("write", t_write);
  if (!run.quiet) {
    std::printf("vtm %s mesh: %s -> %s\n", vtm::version(), name.c_str(),
                run.output.empty() ? "(not written)" : run.output.c_str());
    for (const std::string& r : info.repairs) std::printf("  input repair: %s\n", r.c_str());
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

int run_mesh(Args& args) {
  std::string input;
  MeshRun run;
  while (!args.done()) {
    const std::string a = args.next();
    if (a == "-h" || a == "--help") {
      std::fputs(kMeshHelp, stdout);
      std::fputs(kPicturesHelp, stdout);
      return kOk;
    } else if (a == "-o" || a == "--output") {
      run.output = args.value(a);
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
    } else if (input.empty()) {
      input = a;
    } else {
      throw UsageError{"mesh: more than one input surface ('" + input + "', '" + a + "')"};
    }
  }
  if (input.empty()) throw UsageError{"mesh: no input surface"};
  if (run.output.empty() && run.json.empty() && !run.pictures.any())
    throw UsageError{"mesh: no output: give -o OUT (and/or --json FILE)"};
  check_pictures("mesh", run.pictures);
  if (!run.output.empty()) vtm::check_mesh_path(run.output);
  const vtm::Surface surface = vtm::read_surface(input);
  return mesh_and_report(surface, input, run);
}

}  // namespace vtm_cli
