// libFuzzer target of the whole pipeline on tiny surfaces: the input
// encodes a surface of at most 32 vertices and 64 triangles; when the
// validator accepts it, vtm::mesh (50 vertices, one thread) must give a
// mesh that check_mesh finds valid. Errors other than BadInput are
// findings, as is an invalid mesh.
//
// Encoding (tests/fuzz/corpus/pipeline holds closed shapes in it):
//   byte 0       flags: bit 0 uniform sizing (K = 0), bit 1 no features,
//                bits 2-7 the seed
//   byte 1       vertex count n = 4 + byte % 29
//   3 n bytes    coordinates, each byte / 16 (a 16-step grid keeps the
//                geometry small: far-flung vertices are another issue's
//                memory bounds, not the fuzzer's business)
//   3 bytes each the triangles' vertices (mod n), at most 64
#include <string>

#include "../../vtm/domain/surface_check.h"
#include "fuzz_check.h"

namespace {

constexpr size_t kMaxTriangles = 64;

bool decode(const uint8_t* data, size_t size, vtm::Surface& s, vtm::Options& o) {
  if (size < 2) return false;
  const uint8_t flags = data[0];
  const size_t n = 4 + data[1] % 29;
  if (size < 2 + 3 * n) return false;
  for (size_t i = 0; i < 3 * n; ++i) s.points.push_back(data[2 + i] / 16.0);
  for (size_t at = 2 + 3 * n; at + 3 <= size && s.num_triangles() < kMaxTriangles; at += 3)
    for (size_t k = 0; k < 3; ++k) s.triangles.push_back(uint32_t(data[at + k] % n));
  o.vertices = 50;
  o.threads = 1;
  // A coarse sizing grid and fewer iterations: a run in milliseconds, not
  // seconds, under the sanitizers; every stage still runs.
  o.max_grid_nodes = 16 * 16 * 16;
  o.iterations = 10;
  o.gradation = flags & 1 ? 0.0 : 1.0;
  if (flags & 2) o.feature_angle = 0;
  o.seed = flags >> 2;
  return true;
}

// True when the validator accepts the surface; other errors than BadInput
// are findings.
bool accepted(vtm::Surface s) {
  try {
    vtm::check_surface(s);
    return true;
  } catch (const vtm::Error& e) {
    if (e.code() != vtm::Error::Code::BadInput)
      vtm_fuzz::finding("check_surface: code " + std::to_string(int(e.code())) + ": " + e.what());
    return false;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  vtm::Surface s;
  vtm::Options o;
  if (!decode(data, size, s, o) || !accepted(s)) return 0;
  vtm::TetMesh m;
  try {
    m = vtm::mesh(s, o);
  } catch (const vtm::Error& e) {
    if (e.code() != vtm::Error::Code::BadInput)
      vtm_fuzz::finding("mesh: code " + std::to_string(int(e.code())) + ": " + e.what());
    return 0;
  }
  const std::vector<std::string> problems = vtm::check_mesh(m);
  if (!problems.empty()) vtm_fuzz::finding("check_mesh: " + problems.front());
  return 0;
}
