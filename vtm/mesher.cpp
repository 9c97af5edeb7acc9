// Compiled as part of vtm.cpp. vtm::mesh: the paper's pipeline (§3), each
// stage a function from plain data to plain data.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "../vtm.h"
#include "domain/aabb_tree.h"
#include "optimise/extract.h"
#include "domain/features.h"
#include "optimise/improve.h"
#include "optimise/labels.h"
#include "sizing/initial_sampling.h"
#include "sizing/material_sizes.h"
#include "domain/inside.h"
#include "domain/lfs.h"
#include "optimise/odt.h"
#include "optimise/sliver.h"
#include "domain/quadrature.h"
#include "domain/winding.h"
#include "sizing/sizing_field.h"
#include "optimise/volume_fit.h"
#include "optimise/worst_tets.h"
#include "memory_budget.h"
#include "mesher.h"
#include "report/quality.h"
#include "util/format.h"
#include "util/parallel.h"
#include "util/vec3.h"

namespace vtm {

namespace mesher_detail {

// Nodes of the sizing grid per requested vertex: enough for the error
// diffusion to spread points smoothly, with a floor and a memory cap (the
// fast marching needs about 20 bytes per node). 32 gave the same mean
// quality as 16 (bunny00, 49K and 100K vertices, K = 1) for twice the
// sizing time; 8 gave a higher one than 16 for half of it (the sweep at
// 20,000 vertices: mean radius ratio 0.8937 -> 0.8952, higher on 51 of its
// 82 models and at most 0.001 lower on the others, cheese +0.025; bunny00
// at 49K 0.8946 -> 0.8956), the field a little smoother between nodes; the
// volume error grew only on boeing's thin wings, -2.7% -> -3.4%. Below
// 13,824 vertices the floor rules.
constexpr size_t kGridNodesPerVertex = 8;
constexpr size_t kGridMinNodes = 48 * 48 * 48;

// The budget after the extraction: when it dropped more than this share of
// the vertices, they are put back inside and optimised for a few more
// iterations, at most this many times.
constexpr double kRefillShare = 0.005;
// Beyond this relative volume error the report warns.
constexpr double kVolumeTolerance = 0.02;
constexpr int kRefillRounds = 3;
constexpr int kRefillIterations = 8;
// The budget is for the output. When the extraction and the quality floor
// still lose more than this share of it (parts thinner than the tets, whose
// surface keeps drawing vertices that no tet keeps), the mesh is made again
// from the initial sites with the budget raised in proportion, at most
// kBudgetRetries times; the run nearest the budget is kept.
constexpr double kBudgetTolerance = 0.01;
constexpr int kBudgetRetries = 2;

// Vertex density of a good isotropic tet mesh of edge length L: that of
// the face-centred cubic packing, sqrt(2) / L^3.
constexpr double kVerticesPerCubicEdge = 1.4142135623730951;

// `--repair` refuses a solid of fewer cells than this on the repair's grid.
constexpr double kRepairMinCells = 8;

// Wall time per phase, in order; a phase run again (the budget's second
// try) adds to its first entry.
class Clock {
 public:
  Clock() : start_(std::chrono::steady_clock::now()) {}
  void lap(const char* phase) {
    const auto now = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(now - start_).count();
    start_ = now;
    for (auto& entry : seconds_)
      if (entry.first == phase) {
        entry.second += seconds;
        return;
      }
    seconds_.emplace_back(phase, seconds);
  }
  const std::vector<std::pair<std::string, double>>& seconds() const { return seconds_; }

 private:
  std::vector<std::pair<std::string, double>> seconds_;
  std::chrono::steady_clock::time_point start_;
};

// The run's progress: each phase reported to the callback as it starts,
// and the Canceller that asks the callback again within the phases (as
// polls) so that returning false stops the run soon in any of them.
class Tracker {
 public:
  explicit Tracker(const Options& o)
      : options_(o),
        cancel_(o.progress ? std::function<bool()>([this] { return ask(true); })
                           : std::function<bool()>()) {}
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;

  void report(const char* phase, int iteration = 0, double move = 0, int total = 0) {
    progress_.phase = phase;
    progress_.iteration = iteration;
    progress_.iterations = total > 0 ? total : options_.iterations;
    progress_.max_move = move;
    if (options_.progress && !ask(false))
      throw Error(Error::Code::Cancelled, "cancelled during " + std::string(phase));
  }
  const Canceller* cancel() const { return &cancel_; }
  const char* phase() const { return progress_.phase; }

 private:
  bool ask(bool poll) {
    Progress p = progress_;
    p.poll = poll;
    return options_.progress(p);
  }

  const Options& options_;
  Progress progress_;
  Canceller cancel_;
};

void check_options(const Options& o) {
  if (o.edge_length <= 0 && o.vertices < 4)
    throw Error(Error::Code::Usage, "the vertex budget must be at least 4");
  if (!(o.gradation >= 0) || !std::isfinite(o.gradation))
    throw Error(Error::Code::Usage, "the gradation K must be a finite number >= 0");
  if (!(o.feature_angle >= 0 && o.feature_angle < 180))
    throw Error(Error::Code::Usage, "the feature angle must be in [0, 180) degrees");
  if (o.iterations < 0) throw Error(Error::Code::Usage, "the iteration count must be >= 0");
  if (!(o.selective_move >= 0) || !std::isfinite(o.selective_move))
    throw Error(Error::Code::Usage, "the selective move threshold must be a finite number >= 0");
  if (o.teleport_every < 0)
    throw Error(Error::Code::Usage, "the teleportation period must be >= 0");
  if (!(o.over_relaxation > 0 && o.over_relaxation < 2))
    throw Error(Error::Code::Usage, "the over-relaxation factor must be in (0, 2)");
  if (!(o.capture_area >= 0) || !std::isfinite(o.capture_area))
    throw Error(Error::Code::Usage, "the capture threshold must be finite and >= 0");
  if (!(o.edge_length >= 0) || !std::isfinite(o.edge_length))
    throw Error(Error::Code::Usage, "the edge length must be a finite number > 0");
}

// What each output vertex may do in the improvement: off the boundary it
// moves freely (unless the optimiser made it a crease or corner vertex);
// on it, a surface vertex slides on the surface and any other stays. With
// no kinds (no iteration ran) every boundary vertex stays.
std::vector<VertexFreedom> improvement_freedom(const TetMesh& mesh,
                                               const std::vector<uint32_t>& source,
                                               const std::vector<uint8_t>& kinds) {
  std::vector<uint8_t> on_boundary(mesh.num_vertices(), 0);
  for (uint32_t v : mesh.triangles) on_boundary[v] = 1;
  std::vector<VertexFreedom> freedom(mesh.num_vertices(), VertexFreedom::fixed);
  for (size_t v = 0; v < freedom.size(); ++v) {
    const uint8_t kind = kinds.empty() ? uint8_t(on_boundary[v] ? kCornerVertex : kInteriorVertex)
                                       : kinds[source[v]];
    if (kind == kCreaseVertex || kind == kCornerVertex) continue;
    if (!on_boundary[v])
      freedom[v] = VertexFreedom::free;
    else if (kind == kSurfaceVertex)
      freedom[v] = VertexFreedom::on_surface;
  }
  return freedom;
}

// What the user must know about the result: a volume that does not follow
// the input's, or pieces lost or split, both signs of parts thinner than
// the tets; with the budget that would resolve them, estimated from the
// edge scale (target edge = edge_scale * mu, mu = lfs at the boundary: at
// edge_scale 1/2 the thinnest parts are four edges across).
std::vector<std::string> result_warnings(const TetMesh& mesh, const SurfaceReport& input, size_t n,
                                         double edge_scale, const Canceller* cancel) {
  std::vector<std::string> out;
  double volume = 0;
  const double* P = mesh.points.data();
  for (size_t t = 0; t < mesh.num_tets(); ++t) {
    const uint32_t* q = &mesh.tets[4 * t];
    volume += tet_volume(P + 3 * q[0], P + 3 * q[1], P + 3 * q[2], P + 3 * q[3]);
  }
  const size_t pieces = connected_pieces(mesh, cancel);
  const double error = input.volume > 0 ? (volume - input.volume) / input.volume : 0;
  const bool volume_off = std::fabs(error) > kVolumeTolerance;
  // (components 0: not known)
  const bool pieces_off = input.components > 0 && pieces != input.components;
  if (!volume_off && !pieces_off) return out;
  const double wanted =
      edge_scale > 0.5 ? double(n) * std::pow(2 * edge_scale, 3.0) : 8.0 * double(n);
  const std::string budget = "parts of the domain are thinner than the tets; about " +
                             std::to_string(size_t(std::ceil(wanted / 1000)) * 1000) +
                             " vertices would resolve them";
  char text[160];
  if (volume_off) {
    std::snprintf(text, sizeof text,
                  "the mesh's volume is %.1f%% %s the input's: ", 100 * std::fabs(error),
                  error < 0 ? "below" : "above");
    out.push_back(text + budget);
  }
  if (pieces_off) {
    std::snprintf(text, sizeof text,
                  "the mesh has %zu connected pieces for the input's %zu: ", pieces,
                  input.components);
    out.push_back(text + budget);
  }
  return out;
}

// Several materials: a warning for each whose volume is more than
// kVolumeTolerance off its region's in the input; info.materials gets the
// figures of the mesh.
void material_warnings(const TetMesh& mesh, MeshInfo& info) {
  std::vector<double> volume(info.materials.size(), 0.0);
  const double* P = mesh.points.data();
  for (size_t t = 0; t < mesh.num_tets(); ++t) {
    const uint32_t* q = &mesh.tets[4 * t];
    const size_t m = size_t(mesh.tet_refs[t] - 1);
    if (m < volume.size())
      volume[m] += tet_volume(P + 3 * q[0], P + 3 * q[1], P + 3 * q[2], P + 3 * q[3]);
  }
  for (size_t m = 0; m < volume.size(); ++m) {
    const double want = info.materials[m].input_volume;
    const double error = want > 0 ? (volume[m] - want) / want : 0;
    if (std::fabs(error) > kVolumeTolerance)
      info.warnings.push_back(format("material %d: the mesh's volume is %.1f%% %s the input's",
                                     info.materials[m].label, 100 * std::fabs(error),
                                     error < 0 ? "below" : "above"));
  }
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace mesher_detail

std::vector<uint8_t> inside_flags(const GridSpec& g, const AabbTree& tree, const Canceller* cancel,
                                  int threads) {
  std::vector<uint8_t> flags(g.num_nodes());
  std::vector<double> xs(size_t(g.n[0]));
  for (int i = 0; i < g.n[0]; ++i) xs[size_t(i)] = g.origin[0] + g.h * i;
  if (tree.winding()) {  // a few microseconds a node: in parallel
    const size_t lines = size_t(g.n[1]) * size_t(g.n[2]);
    parallel_for(lines, threads_or_all(threads), 16, [&](size_t lo, size_t hi) {
      for (size_t line = lo; line < hi; ++line) {
        poll(cancel);
        const int j = int(line % size_t(g.n[1])), k = int(line / size_t(g.n[1]));
        double p[3];
        g.position(0, j, k, p);
        inside_line(tree, 0, p, xs.data(), xs.size(), &flags[g.index(0, j, k)]);
      }
    });
    return flags;
  }
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j) {
      if ((j & 15) == 0) poll(cancel);
      double p[3];
      g.position(0, j, k, p);
      inside_line(tree, 0, p, xs.data(), xs.size(), &flags[g.index(0, j, k)]);
    }
  return flags;
}

double feature_scale(const SurfaceReport& report, const Options& options) {
  using namespace mesher_detail;
  if (options.edge_length > 0) return options.edge_length;
  const double volume = std::fabs(report.volume);
  if (!(volume > 0) || options.vertices == 0) return 0;
  return std::cbrt(kVerticesPerCubicEdge * volume / double(options.vertices));
}

size_t vertices_for_scale(const SurfaceReport& report, double scale) {
  using namespace mesher_detail;
  const double volume = std::fabs(report.volume);
  if (!(scale > 0) || !(volume > 0)) return 0;
  const double n = kVerticesPerCubicEdge * volume / (scale * scale * scale);
  return n < 1e12 ? size_t(std::ceil(n / 1000)) * 1000 : size_t(1e12);
}

namespace mesher_detail {

// The domain of `--repair` for an input check_surface refused (`refusal`):
// {w >= 1/2}, bounded by what repair_boundary kept; d.report as far as the
// repair knows it (no shells, no Euler characteristic).
void repaired_domain(const Surface& input, const Options& options, const std::string& refusal,
                     Domain& d) {
  RepairOptions ro;
  ro.threads = options.threads;
  RepairedBoundary rb = repair_boundary(input, ro);
  const RepairReport& r = rb.report;
  // A handful of cells of the repair's grid: no solid worth meshing.
  const double cell = r.grid_cells > 0 ? 1.0 / r.grid_cells : 0;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t v = 0; v < rb.boundary.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], rb.boundary.points[3 * v + k]);
      hi[k] = std::max(hi[k], rb.boundary.points[3 * v + k]);
    }
  const double longest = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 0.0});
  const double few_cells = kRepairMinCells * std::pow(cell * longest, 3.0);
  if (rb.boundary.triangles.empty() || !(r.volume > few_cells))
    throw Error(Error::Code::BadInput,
                "repair: the input's winding number reaches 1/2 nowhere (or only in a sliver "
                "of " +
                    format("%.3g", r.volume) +
                    "): there is no inside to mesh, as for an open sheet. The surface as it is: " +
                    refusal);
  d.surface = std::move(rb.boundary);
  d.winding = std::make_shared<const WindingNumber>(std::move(rb.winding));
  d.repair = r;
  SurfaceReport& rep = d.report;
  rep.vertices = d.surface.num_vertices();
  rep.triangles = d.surface.num_triangles();
  rep.shells = r.pieces;
  rep.components = r.components;
  rep.volume = r.volume;
  for (int k = 0; k < 3; ++k) rep.lo[k] = lo[k], rep.hi[k] = hi[k];
  rep.repairs.push_back("refused as it is (" + refusal + ")");
  rep.repairs.push_back(format(
      "meshed by its winding number: %zu of %zu triangles kept as boundary (%zu reversed, %zu "
      "inside the solid and %zu outside it dropped), %zu holes capped by %zu triangles, "
      "volume %.6g",
      r.kept + r.kept_reversed, r.input_triangles, r.kept_reversed, r.buried, r.outside,
      r.filled_holes, r.fill_triangles, r.volume));
}

}  // namespace mesher_detail

namespace mesher_detail {
void finish_domain(const Options& options, MeshInfo& info, bool with_lfs, const Canceller* cancel,
                   Domain& d);
}  // namespace mesher_detail

Domain prepare_domain(const Surface& input, const Options& options, MeshInfo& info, bool with_lfs,
                      const Canceller* cancel) {
  using namespace mesher_detail;
  Domain d;
  d.surface = input;
  SurfaceCheckOptions check;
  check.allow_self_intersections = options.allow_self_intersections;
  check.threads = options.threads;
  try {
    d.report = check_surface(d.surface, check);
  } catch (const Error& e) {
    if (!options.repair || e.code() != Error::Code::BadInput) throw;
    std::string refusal = e.what();
    const size_t hint = refusal.rfind(kRepairHint);
    if (hint != std::string::npos) refusal.erase(hint);
    repaired_domain(input, options, refusal, d);
  }
  info.repairs = d.report.repairs;
  poll(cancel);
  d.tree.build(d.surface);
  d.tree.set_winding(d.winding.get());
  if (!d.winding) build_inside_cells(d.tree);  // a winding number is not constant in a cell
  finish_domain(options, info, with_lfs, cancel, d);
  return d;
}

Domain prepare_material_domain(const std::vector<Surface>& materials,
                               const std::vector<Surface>& voids, const Options& options,
                               MeshInfo& info, bool with_lfs, const Canceller* cancel) {
  using namespace mesher_detail;
  Domain d;
  auto mc =
      std::make_shared<MaterialComplex>(build_material_complex(materials, voids, options.threads));
  d.surface = mc->surface;
  d.report = mc->report;
  info.repairs = d.report.repairs;
  info.materials = mc->materials;
  poll(cancel);
  // Distances and projections see every triangle, interfaces included;
  // the inside tests the outer boundary alone.
  auto outer = std::make_shared<AabbTree>();
  outer->build(d.surface.points.data(), d.surface.num_vertices(), d.surface.triangles.data(),
               mc->boundary_triangles);
  build_inside_cells(*outer);
  d.tree.build(d.surface);
  d.tree.set_inside_tree(outer.get());
  d.outer = std::move(outer);
  d.materials = std::move(mc);
  finish_domain(options, info, with_lfs, cancel, d);
  return d;
}

namespace mesher_detail {

// The rest of prepare_domain once d.surface, d.report and d.tree are set:
// the features and the lfs.
void finish_domain(const Options& options, MeshInfo& info, bool with_lfs, const Canceller* cancel,
                   Domain& d) {
  poll(cancel);
  FeatureOptions fo;
  fo.angle_degrees = options.feature_angle;
  fo.scale = feature_scale(d.report, options);
  fo.threads = options.threads;
  if (d.winding) {
    fo.smooth_from = d.repair.kept + d.repair.kept_reversed;
    fo.border_creases = false;
  }
  d.features = detect_features(d.surface, fo);
  info.feature_scale = fo.scale;
  info.crease_edges = d.features.num_edges();
  info.corners = d.features.corners.size();
  info.crease_candidates = d.features.candidate_edges;
  info.crowded_creases = d.features.crowded_dropped;
  info.crowded_keep_vertices = vertices_for_scale(d.report, d.features.crowded_keep_scale);
  poll(cancel);
  if (!with_lfs) return;
  LfsOptions lfs_options;
  lfs_options.feature_angle_degrees = options.feature_angle;
  lfs_options.creases = &d.features.edges;  // the creases as the mesher fits them
  lfs_options.threads = options.threads;
  lfs_options.cancel = cancel;
  if (d.winding) {  // the caps of holes are made up: the lfs is the input's
    Surface kept;
    kept.points = d.surface.points;
    const size_t n = d.repair.kept + d.repair.kept_reversed;
    kept.triangles.assign(d.surface.triangles.begin(), d.surface.triangles.begin() + 3 * n);
    d.lfs.build(kept, lfs_options);
  } else {
    d.lfs.build(d.surface, lfs_options);
  }
  const std::vector<double>& l = d.lfs.sample_lfs();
  info.lfs_min = *std::min_element(l.begin(), l.end());
  info.lfs_max = *std::max_element(l.begin(), l.end());
  info.lfs_median = median_of(l);
}

}  // namespace mesher_detail

SizingGrid build_sizing(const Domain& d, const Options& options, size_t budget, MeshInfo& info,
                        const Canceller* cancel) {
  using namespace mesher_detail;
  const GridSpec grid =
      make_grid(d.report.lo, d.report.hi, std::max(kGridMinNodes, kGridNodesPerVertex * budget),
                std::max(options.max_grid_nodes, size_t(4 * 4 * 4)));
  std::vector<uint8_t> flags = inside_flags(grid, d.tree, cancel, options.threads);
  for (int k = 0; k < 3; ++k) info.grid[k] = grid.n[k];
  if (!options.sizing && options.gradation == 0) {
    // K = 0: mu = min_s lfs(s) everywhere, a constant; no marching needed.
    const std::vector<double>& l = d.lfs.sample_lfs();
    SizingGrid field;
    field.grid = grid;
    field.inside = std::move(flags);
    field.mu.assign(grid.num_nodes(),
                    l.empty() ? 1.0f : float(*std::min_element(l.begin(), l.end())));
    return field;
  }
  if (!options.sizing) {
    BoundarySizes boundary;
    boundary.xyz = d.lfs.samples();
    boundary.lfs = d.lfs.sample_lfs();
    return sizing_by_fast_marching(grid, boundary, options.gradation, std::move(flags), cancel,
                                   threads_or_all(options.threads));
  }
  SizingGrid field;
  field.grid = grid;
  field.inside = std::move(flags);
  field.mu.resize(grid.num_nodes());
  for (int k = 0; k < grid.n[2]; ++k)
    for (int j = 0; j < grid.n[1]; ++j) {
      poll(cancel);
      for (int i = 0; i < grid.n[0]; ++i) {
        double x[3];
        grid.position(i, j, k, x);
        const double m = options.sizing(x);
        if (!(m > 0) || !std::isfinite(m))
          throw Error(Error::Code::Usage, "the sizing function must be finite and > 0");
        field.mu[grid.index(i, j, k)] = float(m);
      }
    }
  return field;
}

namespace mesher_detail {

// What the stages after the sizing read.
struct MeshContext {
  const Options& options;
  const Domain& domain;
  const SizingGrid& field;
  const SizingFunction& mu;
  Tracker& tracker;
};

// Refuses a vertex count (and a grid of grid_nodes) that would not fit in
// options.max_memory_bytes; `what` names what asks for it.
void check_count_memory(const Options& options, double vertices, double grid_nodes,
                        size_t triangles, const std::string& what) {
  MemoryEstimate estimate;
  estimate.vertices = vertices;
  estimate.grid_nodes = grid_nodes;
  estimate.triangles = double(triangles);
  check_memory(estimate, options, what.c_str());
}

// The budget's memory, before anything is made: its sizing grid as
// build_sizing will size it.
void check_budget_memory(const Options& options, size_t triangles) {
  const double n = double(options.vertices);
  const double grid = std::min(std::max(double(kGridMinNodes), double(kGridNodesPerVertex) * n),
                               double(std::max(options.max_grid_nodes, size_t(64))));
  check_count_memory(options, n, grid, triangles,
                     format("the budget of %zu vertices", options.vertices));
}

// The vertex count: the budget, or what the edge length asks for.
size_t vertex_count(const Options& options, const SizingGrid& field, size_t triangles) {
  if (options.edge_length <= 0) return options.vertices;
  const GridSpec& grid = field.grid;
  double mu_min = INFINITY, mass = 0;
  const double dv = grid.h * grid.h * grid.h;
  for (size_t node = 0; node < grid.num_nodes(); ++node)
    if (field.inside[node]) {
      const double m = field.mu[node];
      mu_min = std::min(mu_min, m);
      mass += dv / (m * m * m);
    }
  const double scale = options.edge_length / mu_min;  // edge length = scale * mu
  const double want = kVerticesPerCubicEdge * mass / (scale * scale * scale);
  check_count_memory(options, want, double(grid.num_nodes()), triangles,
                     format("the edge length %g (%.3g vertices)", options.edge_length, want));
  if (!(want < 5e8)) throw Error(Error::Code::Usage, "the edge length asks for too many vertices");
  return std::max<size_t>(4, size_t(std::llround(want)));
}

// The vertex count of each refinement stage (§3.6), the last one n: with
// refinement, stages growing by (1 + refinement_growth) from about
// refinement_min_vertices / 2; else n alone.
std::vector<size_t> refinement_stages(const Options& options, bool refine, size_t n) {
  std::vector<size_t> stages{n};
  if (refine && n >= options.refinement_min_vertices && options.refinement_growth > 0 &&
      options.iterations > 0)
    while (double(stages.back()) / (1 + options.refinement_growth) >=
               double(options.refinement_min_vertices) / 2 &&
           stages.size() < 12)
      stages.push_back(
          size_t(std::llround(double(stages.back()) / (1 + options.refinement_growth))));
  std::reverse(stages.begin(), stages.end());
  return stages;
}

// The budget's edge length in units of mu: n = sqrt(2) * mass / scale^3.
double budget_edge_scale(const SizingGrid& field, size_t n) {
  const GridSpec& grid = field.grid;
  double mass = 0;
  const double dv = grid.h * grid.h * grid.h;
  for (size_t node = 0; node < grid.num_nodes(); ++node)
    if (field.inside[node]) mass += dv / (double(field.mu[node]) * field.mu[node] * field.mu[node]);
  return std::cbrt(kVerticesPerCubicEdge * mass / double(n));
}

// The boundary quadrature (§3.5) weighted by the sizing field, its sample
// counts from the boundary vertices to expect at edge edge_scale * mu.
OdtBoundary boundary_quadrature(const MeshContext& c, double edge_scale, size_t n, MeshInfo& info) {
  const Surface& surface = c.domain.surface;
  const Features& features = c.domain.features;
  // Per triangle its unit normal and, from its area, the boundary vertices
  // to expect: the surface covered by the hexagonal cells of a triangular
  // lattice of edge edge_scale * mu.
  std::vector<float> normals(3 * surface.num_triangles());
  double boundary_vertices = 0;
  for (size_t t = 0; t < surface.num_triangles(); ++t) {
    const double* a = &surface.points[3 * size_t(surface.triangles[3 * t])];
    const double* b = &surface.points[3 * size_t(surface.triangles[3 * t + 1])];
    const double* q = &surface.points[3 * size_t(surface.triangles[3 * t + 2])];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]},
                 w[3] = {q[0] - a[0], q[1] - a[1], q[2] - a[2]};
    double nrm[3];
    vec3::cross(u, w, nrm);
    const double len = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
    for (int k = 0; k < 3; ++k) normals[3 * t + size_t(k)] = len > 0 ? float(nrm[k] / len) : 0.0f;
    const double g[3] = {(a[0] + b[0] + q[0]) / 3, (a[1] + b[1] + q[1]) / 3,
                         (a[2] + b[2] + q[2]) / 3};
    const double edge = edge_scale * c.mu(g);
    if (edge > 0) boundary_vertices += 0.5 * len / (0.8660254037844386 * edge * edge);
  }
  const QuadratureCounts counts =
      default_quadrature_counts(surface, features, n, boundary_vertices);
  const Canceller* cancel = c.tracker.cancel();
  const unsigned threads = threads_or_all(c.options.threads);
  Quadrature quadrature =
      make_quadrature(surface, features, counts, c.options.seed, cancel, threads);
  info.surface_samples = quadrature.surface.size();
  info.crease_samples = quadrature.crease.size();
  std::vector<double> crease_segments(6 * features.num_edges());
  for (size_t e = 0; e < features.num_edges(); ++e)
    for (int end = 0; end < 2; ++end)
      for (int k = 0; k < 3; ++k)
        crease_segments[6 * e + 3 * size_t(end) + size_t(k)] =
            surface.points[3 * size_t(features.edges[2 * e + size_t(end)]) + size_t(k)];
  // The sizing grid may be read from several threads; a user's sizing
  // function is called from one (see OdtOptions::mu_thread_safe).
  return make_odt_boundary(std::move(quadrature), c.mu, c.domain.tree, std::move(crease_segments),
                           normals, cancel, c.options.sizing ? 1u : threads);
}

// The optimisation's state from stage to stage and into the extraction.
struct Optimisation {
  OdtOptions odt;                // the final stage's options (callback included)
  OdtBoundary boundary;          // the weighted quadrature
  std::vector<double> points;    // the sites, 3 per vertex
  vtm_delaunay::Delaunay dt;     // their Delaunay triangulation
  std::vector<uint8_t> kinds;    // of every vertex at the last iteration
  std::vector<uint32_t> owners;  // each quadrature sample's nearest vertex, from stage to stage
};

// An interface between materials captures vertices from both sides, twice
// as fast as a boundary does from one: its excess is moved off every
// kInterfaceBalanceEvery iterations instead of OdtOptions' 5 (at 10K
// vertices, bunny00 in a sphere: mean radius ratio 0.855 -> 0.866; four
// nested spheres 0.877 -> 0.881; boxes sharing faces the same).
constexpr int kInterfaceBalanceEvery = 2;

// The options of the minimisation, from the user's and the edge scale;
// interfaces: the domain has some (several materials).
OdtOptions odt_options(const Options& options, double edge_scale, bool interfaces) {
  OdtOptions odt;
  odt.max_iterations = options.iterations;
  odt.tolerance = options.tolerance;
  odt.threads = options.threads;
  odt.mu_thread_safe = !options.sizing;
  odt.selective_move = options.selective_move;
  odt.teleport_every = options.teleport_every;
  odt.capture_area = options.capture_area;
  odt.over_relaxation = options.over_relaxation;
  odt.edge_scale = edge_scale;
  if (interfaces) odt.balance_every = kInterfaceBalanceEvery;
  return odt;
}

// The per-iteration figures of the run, summed into info.
void summarise_iterations(const std::vector<OdtIteration>& record, size_t final_start,
                          MeshInfo& info) {
  info.iterations = int(record.size());
  for (size_t i = 0; i < record.size(); ++i) {
    const OdtIteration& it = record[i];
    if (it.selective && info.selective_from == 0) info.selective_from = int(i + 1);
    info.teleported += it.teleported;
    info.captures_refused += it.refused;
    if (i >= final_start && it.balancing_over) info.late_captures += it.captured;
    info.vertex_updates += it.updated;
    info.sample_walks += it.walks;
    info.seconds_delaunay += it.seconds_delaunay;
    info.seconds_quadrature += it.seconds_quadrature;
    info.seconds_update += it.seconds_update;
  }
  info.last_move = record.empty() ? 0 : record.back().max_move;
}

// §3.5-3.6: the minimisation, stage by stage: each stage's iterations, then
// (but after the last) the next stage's sites at the refinement sites. n
// becomes the vertex count reached.
void optimise_stages(const MeshContext& c, const std::vector<size_t>& stages, size_t& n,
                     Optimisation& run, MeshInfo& info) {
  const Options& options = c.options;
  // The refinement stages run refinement_iterations each, the last stage
  // (the full budget) `iterations`: the final quality depends on those.
  const int stage_iterations = int(stages.size() - 1) * options.refinement_iterations;
  const int final_iterations = options.iterations;
  const int total_iterations = stage_iterations + final_iterations;
  Tracker& tracker = c.tracker;
  run.odt.on_iteration = [&tracker, total_iterations](int iteration, double move) {
    tracker.report("optimise", iteration, move, total_iterations);
    return true;
  };
  std::vector<OdtIteration> record;
  size_t final_start = 0;  // the final stage's first iteration in record
  try {
    if (options.iterations > 0) {
      for (size_t stage = 0; stage < stages.size(); ++stage) {
        const bool last = stage + 1 == stages.size();
        OdtOptions o = run.odt;
        o.edge_scale = run.odt.edge_scale * std::cbrt(double(n) / double(stages[stage]));
        o.max_iterations = last ? final_iterations : options.refinement_iterations;
        o.selective_move = last ? options.selective_move : 0;
        o.teleport_every = last ? options.teleport_every : 0;
        if (!last) o.balance_every = 0;
        const int done = int(record.size());
        if (last) final_start = record.size();
        o.on_iteration = [&run, done](int iteration, double move) {
          return run.odt.on_iteration(done + iteration, move);
        };
        std::vector<OdtIteration> r = optimize(run.points, run.boundary, c.mu, o, run.dt,
                                               last ? &run.kinds : nullptr, &run.owners);
        record.insert(record.end(), r.begin(), r.end());
        if (!last) {
          poll(c.tracker.cancel());
          const std::vector<double> sites = refinement_sites(
              run.dt, run.points, c.mu, c.domain.tree, stages[stage + 1] - run.points.size() / 3);
          run.points.insert(run.points.end(), sites.begin(), sites.end());
        }
      }
      n = run.points.size() / 3;
    } else {
      vtm_delaunay::Options o;
      o.threads = threads_or_all(options.threads);  // the same tets on any count
      run.dt.build(run.points.data(), n, o);
    }
  } catch (const vtm_delaunay::Error& e) {
    throw Error(Error::Code::Internal, std::string("Delaunay: ") + e.what());
  }
  summarise_iterations(record, final_start, info);
}

// §3.7: the inside tets. The budget (beyond the paper): vertices whose tets
// all fell outside the domain (in parts thinner than the tets) are dropped
// by the extraction. When more than kRefillShare of the budget is lost,
// they are replaced by as many at the refinement sites inside, and a few
// more iterations settle them. source receives each output vertex's index
// in run.points.
TetMesh extract_with_refill(const MeshContext& c, size_t n, Optimisation& run,
                            std::vector<uint32_t>& source, MeshInfo& info) {
  const AabbTree& tree = c.domain.tree;
  const size_t components = c.domain.report.components;
  const int threads = c.options.threads;
  const Canceller* cancel = c.tracker.cancel();
  ExtractStats extract;
  TetMesh result = extract_mesh(run.dt, run.points, tree, kKeepDistance, &extract, &source, threads,
                                components, cancel);
  for (int round = 0; round < kRefillRounds && !run.kinds.empty() &&
                      double(extract.unused_vertices) > kRefillShare * double(n);
       ++round) {
    std::vector<uint8_t> used(run.points.size() / 3, 0);
    for (uint32_t v : source) used[v] = 1;
    // After a round, a share p of what it added was dropped again (thin
    // parts keep losing vertices): add unused / (1 - p), p at most 1/2.
    const double again =
        info.refilled_vertices > 0
            ? std::min(0.5, double(extract.unused_vertices) / double(info.refilled_vertices))
            : 0.0;
    // Never more than N + 0.5% in the mesh, should none be dropped again.
    const size_t in_mesh = source.size(), most = n + n / 200;
    const size_t wanted =
        std::min<size_t>(size_t(std::llround(double(extract.unused_vertices) / (1 - again))),
                         most > in_mesh ? most - in_mesh : 0);
    const std::vector<double> sites = refinement_sites(run.dt, run.points, c.mu, tree, wanted);
    poll(cancel);
    std::vector<double> kept;
    kept.reserve(run.points.size());
    for (size_t v = 0; v < used.size(); ++v)
      if (used[v]) kept.insert(kept.end(), &run.points[3 * v], &run.points[3 * v] + 3);
    kept.insert(kept.end(), sites.begin(), sites.end());
    // Too few points for a Delaunay: nothing left to refill from.
    if (kept.size() < 3 * 4) break;
    run.points = std::move(kept);
    run.owners.clear();
    std::vector<uint8_t> kinds_before = run.kinds;  // those of source, if the round fails
    OdtOptions o = run.odt;
    o.max_iterations = kRefillIterations;
    o.selective_move = 0;
    o.teleport_every = 0;
    const int done = info.iterations;
    o.on_iteration = [&run, done](int iteration, double move) {
      return run.odt.on_iteration(done + iteration, move);
    };
    try {
      info.iterations +=
          int(optimize(run.points, run.boundary, c.mu, o, run.dt, &run.kinds, &run.owners).size());
    } catch (const vtm_delaunay::Error& e) {
      throw Error(Error::Code::Internal, std::string("Delaunay: ") + e.what());
    }
    info.refilled_vertices += sites.size() / 3;
    ExtractStats again_stats;
    std::vector<uint32_t> again_source;
    TetMesh again_mesh = extract_mesh(run.dt, run.points, tree, kKeepDistance, &again_stats,
                                      &again_source, threads, components, cancel);
    // A round that loses every tet (a domain too sharp for its sites, e.g.
    // a needle-like tetrahedron without feature detection: the pipeline
    // fuzzer's) keeps the last mesh; vtm::mesh's budget retries take over.
    if (again_mesh.tets.empty() && !result.tets.empty()) {
      run.kinds = std::move(kinds_before);
      break;
    }
    extract = again_stats;
    source = std::move(again_source);
    result = std::move(again_mesh);
  }
  info.dropped_vertices = extract.unused_vertices;
  info.islands_dropped = extract.islands_dropped;
  return result;
}

// Beyond the paper: flips and smoothing off the Delaunay mesh, the volume
// fit and the quality floor.
void improve_stage(const MeshContext& c, const std::vector<uint32_t>& source,
                   const std::vector<uint8_t>& kinds, TetMesh& result, MeshInfo& info) {
  const AabbTree& tree = c.domain.tree;
  std::vector<VertexFreedom> freedom = improvement_freedom(result, source, kinds);
  ImproveOptions io;
  io.cancel = c.tracker.cancel();
  io.threads = c.options.threads;
  poll(io.cancel);
  const ImproveStats is = improve_mesh(result, freedom, &tree, io);
  info.improve_flips = is.flips;
  info.improve_moves = is.moves;
  // The boundary's volume: surface vertices off the surface by the chord
  // gap of their triangles.
  poll(io.cancel);
  info.volume_moves = fit_boundary_volume(result, freedom, tree);
  poll(io.cancel);
  // The quality floor: the bad tets left, peeled off the boundary, flipped,
  // smoothed by their worst tet or, last, their short edges collapsed.
  WorstTetOptions wo;
  wo.cancel = io.cancel;
  const WorstTetStats ws = repair_worst_tets(result, freedom, &tree, wo);
  info.bad_tets_before = ws.bad_before;
  info.bad_tets_after = ws.bad_after;
  info.peeled_tets = ws.peeled;
  info.floor_flips = ws.flips;
  info.floor_collapses = ws.collapses;
  info.floor_moves = ws.moves;
  info.features_released = ws.released;
  info.dropped_vertices += ws.dropped_vertices;
}

// §3.4 to the end at vertex count n (which becomes the count the
// optimisation reached): initial sites, minimisation, sliver removal,
// extraction, improvement.
TetMesh mesh_at_count(const MeshContext& c, size_t& n, MeshInfo& info, Clock& clock) {
  const Options& options = c.options;
  const Features& features = c.domain.features;
  const AabbTree& tree = c.domain.tree;

  // §3.4: initial sites by error diffusion; with refinement (§3.6) only a
  // fraction of the budget at first.
  const Canceller* cancel = c.tracker.cancel();
  c.tracker.report("sampling");
  const bool refine = options.refinement == Options::Refinement::always ||
                      (options.refinement == Options::Refinement::automatic &&
                       (features.num_edges() > 0 || !features.corners.empty()));
  info.refinement = refine;
  const std::vector<size_t> stages = refinement_stages(options, refine, n);
  Optimisation run;
  run.points = initial_sampling(
      c.field, stages.front(), options.seed, [&tree](const double* p) { return inside(tree, p); },
      cancel);
  const double edge_scale = budget_edge_scale(c.field, n);
  poll(cancel);
  run.boundary = boundary_quadrature(c, edge_scale, n, info);
  clock.lap("sampling");

  // §3.5: the minimisation.
  const MaterialComplex* mc = c.domain.materials.get();
  run.odt =
      odt_options(options, edge_scale, mc && mc->boundary_triangles < mc->surface.num_triangles());
  run.odt.cancel = cancel;
  run.dt.set_interrupt([cancel] { cancel->poll(); });
  info.edge_scale = edge_scale;
  optimise_stages(c, stages, n, run, info);
  clock.lap("optimise");

  // §3.6: the slivers ODT leaves, moved away vertex by vertex.
  if (options.sliver_removal && !run.kinds.empty()) {
    c.tracker.report("slivers");
    SliverOptions so;
    so.seed = options.seed;
    so.threads = run.odt.mu_thread_safe ? options.threads : 1;
    const SliverStats ss =
        remove_slivers(run.points, run.kinds, run.dt, tree, c.mu, run.odt.edge_scale, so);
    info.slivers_before = ss.slivers_before;
    info.slivers_after = ss.slivers_after;
    info.sliver_moves = ss.moves;
    clock.lap("slivers");
  }

  // §3.7: the inside tets, the budget kept.
  c.tracker.report("extract");
  std::vector<uint32_t> source;
  TetMesh result = extract_with_refill(c, n, run, source, info);
  if (c.domain.materials) {  // several materials: the tets labelled
    const LabelStats ls =
        label_materials(result, c.domain.materials->labeler, options.threads, cancel);
    info.material_relabelled = ls.relabelled;
  }
  clock.lap("extract");

  if (options.improvement) {
    c.tracker.report("improve");
    improve_stage(c, source, run.kinds, result, info);
    clock.lap("improve");
  }
  return result;
}

// vtm::mesh from §3.3 on, on the prepared domain.
TetMesh mesh_domain(const Domain& domain, const Options& options, MeshInfo& info, Clock& clock,
                    Tracker& tracker, MeshInfo* info_out) {
  // §3.3: the sizing field on a grid, by fast marching from the boundary.
  tracker.report("sizing");
  const size_t budget_guess = options.edge_length > 0 ? size_t(1) << 16 : options.vertices;
  SizingGrid field = build_sizing(domain, options, budget_guess, info, tracker.cancel());
  // Several materials with sizes of their own: the field there, and the
  // count when every material has one.
  size_t sized_count = 0;
  if (domain.materials && !options.material_edge_lengths.empty())
    sized_count = apply_material_sizes(field, domain.materials->labeler,
                                       options.material_edge_lengths, options.vertices,
                                       options.gradation, options.threads, tracker.cancel());
  const SizingFunction mu =
      options.sizing ? SizingFunction(options.sizing)
                     : SizingFunction([&field](const double* p) { return field.eval(p); });
  clock.lap("sizing");

  const MeshContext context{options, domain, field, mu, tracker};
  const size_t wanted =
      sized_count > 0 ? sized_count : vertex_count(options, field, domain.surface.num_triangles());
  if (sized_count > 0)
    check_count_memory(options, double(wanted), double(field.grid.num_nodes()),
                       domain.surface.num_triangles(),
                       format("the material sizes (%zu vertices)", wanted));
  const MeshInfo before = info;
  size_t n = wanted;
  TetMesh result = mesh_at_count(context, n, info, clock);
  info.sites = n;
  const auto miss = [wanted](size_t count) { return std::abs(double(count) - double(wanted)); };
  // A try is worth making when the last one placed all its sites (in a
  // domain thinner than the tets everywhere, the refinement stages find too
  // few, and more would not be placed either).
  size_t asked = wanted, sites = n, count = result.num_vertices();
  for (int retry = 1;
       retry <= kBudgetRetries && count > 0 && miss(count) > kBudgetTolerance * double(wanted) &&
       double(sites) >= (1 - kBudgetTolerance) * double(asked);
       ++retry) {
    MeshInfo again = before;
    asked = sites = size_t(std::llround(double(sites) * double(wanted) / double(count)));
    poll(tracker.cancel());
    TetMesh other = mesh_at_count(context, sites, again, clock);
    count = other.num_vertices();
    again.sites = sites;
    if (miss(count) < miss(result.num_vertices())) {
      result = std::move(other);
      info = std::move(again);
    }
    info.budget_retries = retry;
  }
  if (result.tets.empty())
    throw Error(Error::Code::Internal, "mesh: the extraction kept no tets of the domain at " +
                                           std::to_string(wanted) + " vertices");
  info.warnings =
      result_warnings(result, domain.report, info.sites, info.edge_scale, tracker.cancel());
  if (domain.materials) {
    // The improvement reorders tets: the triangles in the order of the final tets.
    result.triangles = region_triangles(result, &result.triangle_refs);
    material_warnings(result, info);
  }
  info.seconds = clock.seconds();
  if (info_out) *info_out = std::move(info);
  return result;
}

// vtm::mesh after the checks of its options.
TetMesh mesh_checked(const Surface& input, const Options& options, MeshInfo* info_out,
                     Tracker& tracker) {
  MeshInfo info;
  Clock clock;
  // §3.1-3.2: the input boundary, validated and repaired; its sharp
  // features and local feature size.
  tracker.report("surface");
  // A uniform field (K = 0) is a constant whatever the lfs: skip it.
  const Domain domain = prepare_domain(input, options, info,
                                       options.sizing || options.gradation > 0, tracker.cancel());
  clock.lap("surface");
  return mesh_domain(domain, options, info, clock, tracker, info_out);
}

// The same for several materials.
TetMesh mesh_materials_checked(const std::vector<Surface>& materials,
                               const std::vector<Surface>& voids, const Options& options,
                               MeshInfo* info_out, Tracker& tracker) {
  MeshInfo info;
  Clock clock;
  tracker.report("surface");
  const Domain domain = prepare_material_domain(
      materials, voids, options, info, options.sizing || options.gradation > 0, tracker.cancel());
  clock.lap("surface");
  return mesh_domain(domain, options, info, clock, tracker, info_out);
}

}  // namespace mesher_detail

namespace mesher_detail {

// Runs a mesh_*_checked, naming the phase of a cancellation.
template <class Run>
TetMesh run_checked(const Options& options, size_t triangles, Run&& run) {
  check_options(options);
  if (options.edge_length <= 0) check_budget_memory(options, triangles);
  Tracker tracker(options);
  try {
    return run(tracker);
  } catch (const Error& e) {
    // The polls say only "cancelled": name the phase.
    if (e.code() != Error::Code::Cancelled || std::string(e.what()) != "cancelled") throw;
    throw Error(Error::Code::Cancelled, "cancelled during " + std::string(tracker.phase()));
  }
}

}  // namespace mesher_detail

TetMesh mesh(const Surface& input, const Options& options, MeshInfo* info_out) {
  using namespace mesher_detail;
  for (double h : options.material_edge_lengths)
    if (h != 0)
      throw Error(Error::Code::Usage,
                  "material sizes are for several materials (vtm::mesh on a list of surfaces)");
  return run_checked(options, input.num_triangles(), [&](Tracker& tracker) {
    return mesh_checked(input, options, info_out, tracker);
  });
}

TetMesh mesh(const std::vector<Surface>& materials, const std::vector<Surface>& voids,
             const Options& options, MeshInfo* info_out) {
  using namespace mesher_detail;
  const std::vector<double>& sizes = options.material_edge_lengths;
  for (size_t i = 0; i < sizes.size(); ++i)
    if (!(sizes[i] >= 0) || !std::isfinite(sizes[i]))
      throw Error(Error::Code::Usage,
                  format("the size of material %zu must be a finite number > 0", i + 1));
  const bool sized = std::any_of(sizes.begin(), sizes.end(), [](double h) { return h > 0; });
  if (sizes.size() > materials.size())
    throw Error(Error::Code::Usage, format("sizes for %zu materials, but %zu materials",
                                           sizes.size(), materials.size()));
  if (sized && (options.edge_length > 0 || options.sizing))
    throw Error(Error::Code::Usage,
                "material sizes go with a vertex budget, not with an edge length or a sizing "
                "function");
  if (materials.size() == 1 && voids.empty()) {
    // One material: the single surface's mesh, bit for bit, labelled; its
    // size is the edge length.
    MeshInfo info;
    Options one = options;
    one.material_edge_lengths.clear();
    if (sized) one.edge_length = sizes[0], one.gradation = 0;  // uniform, as in a sized material
    TetMesh m = mesh(materials.front(), one, &info);
    m.tet_refs.assign(m.num_tets(), 1);
    m.triangle_refs.assign(m.triangles.size() / 3, boundary_ref(1));
    if (info_out) {
      MaterialInfo mi;
      mi.label = 1;
      Surface checked = materials.front();
      SurfaceCheckOptions check;
      check.allow_self_intersections = true;  // checked already
      try {
        mi.input_volume = check_surface(checked, check).volume;
      } catch (const Error&) {  // meshed by --repair: not known here
      }
      mi.boundary_triangles = checked.num_triangles();
      info.materials = {mi};
      *info_out = std::move(info);
    }
    return m;
  }
  if (options.repair)
    throw Error(Error::Code::Usage, "--repair meshes one surface: not several materials");
  size_t triangles = 0;
  for (const Surface& s : materials) triangles += s.num_triangles();
  for (const Surface& s : voids) triangles += s.num_triangles();
  return run_checked(options, triangles, [&](Tracker& tracker) {
    return mesh_materials_checked(materials, voids, options, info_out, tracker);
  });
}

TetMesh mesh(const std::vector<Surface>& materials, const Options& options, MeshInfo* info) {
  return mesh(materials, {}, options, info);
}

}  // namespace vtm
