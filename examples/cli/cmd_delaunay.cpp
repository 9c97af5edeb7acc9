// `vtm delaunay POINTS [-o OUT.mesh] [--seed S] [--threads T] [-q]`
#include <cstdio>

#include "../../delaunay/delaunay.h"
#include "cli.h"
#include "point_file.h"

namespace vtm_cli {

namespace {

// Triangulates, turning the kernel's errors into input errors about `what`.
void triangulate(vtm_delaunay::Delaunay& dt, const std::vector<double>& xyz, uint64_t seed,
                 unsigned threads, const std::string& what) {
  vtm_delaunay::Options options;
  options.seed = seed;
  options.threads = threads;  // 0: all; the same tets on any count
  try {
    dt.build(xyz.data(), xyz.size() / 3, options);
  } catch (const vtm_delaunay::Error& e) {
    throw vtm::Error(vtm::Error::Code::BadInput, what + ": " + e.what());
  }
}

}  // namespace

int run_delaunay(Args& args) {
  std::string input, output;
  uint64_t seed = 0;
  unsigned threads = 0;
  bool quiet = false;
  while (!args.done()) {
    std::string a = args.next();
    if (a == "-o" || a == "--output") {
      output = args.value(a);
    } else if (a == "--seed") {
      seed = uint64_t(args.integer(a, 0, (1ll << 62)));
    } else if (a == "--threads") {
      threads = unsigned(args.integer(a, 0, 64));
    } else if (a == "-q" || a == "--quiet") {
      quiet = true;
    } else if (a.size() > 1 && a[0] == '-') {
      throw UsageError{"delaunay: unknown option '" + a + "'"};
    } else if (input.empty()) {
      input = a;
    } else {
      throw UsageError{"delaunay: more than one input file ('" + input + "', '" + a + "')"};
    }
  }
  if (input.empty()) throw UsageError{"delaunay: no POINTS file given"};

  const double t0 = now_seconds();
  std::vector<double> xyz = read_points(input);
  const double t1 = now_seconds();
  vtm_delaunay::Delaunay dt;
  triangulate(dt, xyz, seed, threads, input);
  const double t2 = now_seconds();
  if (!output.empty()) {
    vtm::TetMesh mesh;
    mesh.points = std::move(xyz);
    mesh.tets = dt.finite_tets();
    vtm::write_mesh(output, mesh);
  }
  const double t3 = now_seconds();
  if (quiet) return kOk;

  const size_t n = dt.num_vertices();
  std::printf("points      %zu (%zu duplicates, not inserted)\n", n, dt.num_duplicates());
  size_t shown = 0;
  for (uint32_t v = 0; v < n && shown < 10; ++v)
    if (dt.duplicate_of(v) != v) {
      std::printf("  point %u duplicates point %u\n", v, dt.duplicate_of(v));
      ++shown;
    }
  if (dt.num_duplicates() > shown) std::printf("  ... and %zu more\n", dt.num_duplicates() - shown);
  std::printf("tetrahedra  %zu\n", dt.num_finite_tets());
  std::printf("time        read %.3f s, triangulate %.3f s", t1 - t0, t2 - t1);
  if (!output.empty()) std::printf(", write %.3f s", t3 - t2);
  std::printf("\n");
  if (!output.empty()) std::printf("wrote       %s\n", output.c_str());
  return kOk;
}

}  // namespace vtm_cli
