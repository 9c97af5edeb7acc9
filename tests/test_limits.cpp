// Limits and interruption through the library: a far vertex, budgets that
// do not fit in memory, cancellation in every phase and during a write, and
// two meshes at once in two threads.
#include <doctest/doctest.h>

#include <chrono>
#include <functional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "tests/cli_run.h"
#include "tests/mesh_fixtures.h"
#include "vtm.h"
#include "vtm/domain/lfs.h"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The torus of the issue: a closed surface with one coordinate far away.
vtm::Surface far_torus() {
  vtm::Surface s = vtm::make_torus(1.0, 0.4, 64, 24);
  s.points[0] = 4294967296.0;
  return s;
}

// The error vtm::mesh throws (or Internal when it throws none), and its text.
std::pair<vtm::Error::Code, std::string> mesh_error(const vtm::Surface& s, const vtm::Options& o) {
  try {
    vtm::mesh(s, o);
  } catch (const vtm::Error& e) {
    return {e.code(), e.what()};
  }
  return {vtm::Error::Code::Internal, "no error"};
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

TEST_CASE("a far vertex: the lfs refuses the needle at once, naming the triangle and the vertex") {
  const vtm::Surface s = far_torus();
  const auto t0 = Clock::now();
  vtm::LocalFeatureSize lfs;
  std::string what;
  try {
    lfs.build(s);
  } catch (const vtm::Error& e) {
    CHECK(e.code() == vtm::Error::Code::BadInput);
    what = e.what();
  }
  CAPTURE(what);
  CHECK(contains(what, "control samples"));
  CHECK(contains(what, "GB"));
  CHECK(contains(what, "4294967296"));  // the far vertex's coordinate
  // vtm::mesh ends the same way, at once (before: minutes, memory growing).
  const auto [code, text] = mesh_error(s, vtm::Options());
  CHECK(code == vtm::Error::Code::BadInput);
  CHECK(contains(text, "control samples"));
  // Uniform sizing skips the lfs: still a clear error, at once.
  vtm::Options uniform;
  uniform.gradation = 0;
  const auto [uniform_code, uniform_text] = mesh_error(s, uniform);
  CHECK(uniform_code == vtm::Error::Code::BadInput);
  CHECK(contains(uniform_text, "is a coordinate far off"));
  CHECK(seconds_since(t0) < 10);
}

TEST_CASE("the lfs sample cap is what refuses: under it a coarse surface is sampled as before") {
  // A coarse torus needs control samples beyond its vertices.
  const vtm::Surface s = vtm::make_torus(1.0, 0.4, 16, 8);
  vtm::LocalFeatureSize lfs;
  lfs.build(s);
  const size_t added = lfs.num_samples() - s.num_vertices();
  REQUIRE(added > 100);
  vtm::LfsOptions o;
  o.max_control_samples = added / 4;  // below what the rounds ask for
  CHECK_THROWS_AS(vtm::LocalFeatureSize().build(s, o), vtm::Error);
  o.max_control_samples = 4 * added;  // the bound is at most a few times the count
  vtm::LocalFeatureSize again;
  again.build(s, o);
  CHECK(again.num_samples() == lfs.num_samples());
}

TEST_CASE("memory: a budget or an edge length that does not fit is refused before it starts") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 64, 24);
  CHECK(vtm::default_max_memory() > 0);
  CHECK(vtm::Options().max_memory_bytes == vtm::default_max_memory());
  const auto t0 = Clock::now();
  vtm::Options o;
  o.vertices = 1000000000;
  // Not a structured binding: clang cannot capture one in CAPTURE.
  vtm::Error::Code code;
  std::string text;
  std::tie(code, text) = mesh_error(torus, o);
  CAPTURE(text);
  CHECK(code == vtm::Error::Code::Usage);
  CHECK(contains(text, "1000000000 vertices"));
  CHECK(contains(text, "GB of memory"));
  // A small cap refuses a budget that fits the machine.
  o.vertices = 20000;
  o.max_memory_bytes = 50000000;  // 50 MB: 20K vertices need about 150
  std::tie(code, text) = mesh_error(torus, o);
  CHECK(code == vtm::Error::Code::Usage);
  CHECK(contains(text, "limit of 0.05 GB"));
  // An edge length is checked once the sizing field gives the count.
  vtm::Options tiny;
  tiny.edge_length = 1e-5;
  std::tie(code, text) = mesh_error(torus, tiny);
  CHECK(code == vtm::Error::Code::Usage);
  CHECK(contains(text, "the edge length 1e-05"));
  CHECK(contains(text, "GB of memory"));
  CHECK(seconds_since(t0) < 10);
  // What fits is meshed.
  o.vertices = 300;
  o.max_memory_bytes = 200000000;
  CHECK(vtm::mesh(torus, o).num_vertices() > 250);
}

TEST_CASE("cancellation: the progress callback is polled in every phase, and stops each soon") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 128, 48);
  vtm::Options o;
  o.vertices = 20000;
  o.iterations = 6;
  // Where polls come, and the longest time without a call.
  std::set<std::string> polled;
  double longest = 0;
  auto last = Clock::now();
  const auto t0 = last;
  o.progress = [&](const vtm::Progress& p) {
    if (p.poll) polled.insert(p.phase);
    longest = std::max(longest, seconds_since(last));
    last = Clock::now();
    return true;
  };
  vtm::mesh(torus, o);
  const double total = seconds_since(t0);
  MESSAGE("longest time without a progress call: " << longest << " s of " << total << " s");
  // Without the polls a whole phase went by (the improvement, a quarter).
  CHECK(longest < 0.1 * total);
  for (const char* phase : {"sizing", "sampling", "optimise", "extract", "improve"}) {
    CAPTURE(phase);
    CHECK(polled.count(phase) == 1);
    // Stop at the first poll of the phase: the run ends soon after.
    Clock::time_point asked{};
    vtm::Options stop = o;
    stop.progress = [&](const vtm::Progress& p) {
      if (!p.poll || p.phase != std::string(phase)) return true;
      asked = Clock::now();
      return false;
    };
    const auto [code, text] = mesh_error(torus, stop);
    CHECK(code == vtm::Error::Code::Cancelled);
    CHECK(text == std::string("cancelled during ") + phase);
    CHECK(seconds_since(asked) < 1.0);
  }
}

TEST_CASE("cancellation during a write: the temporary is removed, the old file stays") {
  const std::string dir = vtm_test::temp_dir("limits_write");
  const vtm::TetMesh big = vtm_test::delaunay_mesh(4000, 7, true);  // ~25K tets: many lines
  const vtm::TetMesh small = vtm_test::cube_mesh();
  for (const bool msh22 : {false, true})
    for (const std::string ext : {".mesh", ".vtk", ".vtu", ".msh", ".ele"}) {
      if (msh22 && ext != ".msh") continue;
      CAPTURE(ext);
      CAPTURE(msh22);
      const std::string path = dir + "/out" + ext;
      vtm::WriteOptions w;
      w.msh22 = msh22;
      vtm::write_mesh(path, small, w);
      const std::vector<std::string> files = vtm_test::list_dir(dir);
      const std::string old = vtm_test::read_file(path);
      int calls = 0;
      w.cancelled = [&] { return ++calls == 3; };  // stop at the third check
      vtm::Error::Code code = vtm::Error::Code::Internal;
      try {
        vtm::write_mesh(path, big, w);
      } catch (const vtm::Error& e) {
        code = e.code();
      }
      CHECK(code == vtm::Error::Code::Cancelled);
      CHECK(calls == 3);
      CHECK(vtm_test::read_file(path) == old);
      CHECK(vtm_test::list_dir(dir) == files);  // no temporary left
      // A callback that never stops changes nothing in the file.
      w.cancelled = [&] { return false; };
      vtm::write_mesh(path, big, w);
      const std::string with = vtm_test::read_file(path);
      w.cancelled = nullptr;
      vtm::write_mesh(path, big, w);
      CHECK(vtm_test::read_file(path) == with);
    }
}

TEST_CASE("no global state: two meshes in two threads at once equal the same one after the other") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 96, 32);
  const vtm::Surface sphere = vtm_test::jittered_sphere(3);
  vtm::Options a, b;
  a.vertices = 3000;
  a.threads = 1;
  b.vertices = 2500;
  b.gradation = 0.5;
  b.threads = 2;
  const vtm::TetMesh first = vtm::mesh(torus, a);
  const vtm::TetMesh second = vtm::mesh(sphere, b);
  vtm::TetMesh x, y;
  std::thread tx([&] { x = vtm::mesh(torus, a); });
  std::thread ty([&] { y = vtm::mesh(sphere, b); });
  tx.join();
  ty.join();
  CHECK(x.points == first.points);  // bit for bit: operator== on doubles
  CHECK(x.tets == first.tets);
  CHECK(x.triangles == first.triangles);
  CHECK(y.points == second.points);
  CHECK(y.tets == second.tets);
  CHECK(y.triangles == second.triangles);
}
