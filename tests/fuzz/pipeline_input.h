// The input encoding of the pipeline fuzz target (fuzz_pipeline.cpp), shared
// with the regression tests that replay its findings: a surface of at most
// 32 vertices and 64 triangles and the options to mesh it with.
//
//   byte 0       flags: bit 0 uniform sizing (K = 0), bit 1 no features,
//                bits 2-7 the seed
//   byte 1       vertex count n = 4 + byte % 29
//   3 n bytes    coordinates, each byte / 16 (a 16-step grid keeps the
//                geometry small: far-flung vertices are another issue's
//                memory bounds, not the fuzzer's business)
//   3 bytes each the triangles' vertices (mod n), at most 64
#pragma once

#include <cstddef>
#include <cstdint>

#include "../../vtm.h"

namespace vtm_fuzz {

constexpr size_t kMaxTriangles = 64;

// False when the input is too short for its vertex count.
inline bool decode_pipeline_input(const uint8_t* data, size_t size, vtm::Surface& s,
                                  vtm::Options& o) {
  if (size < 2) return false;
  const uint8_t flags = data[0];
  const size_t n = 4 + data[1] % 29;
  if (size < 2 + 3 * n) return false;
  for (size_t i = 0; i < 3 * n; ++i) s.points.push_back(data[2 + i] / 16.0);
  for (size_t at = 2 + 3 * n; at + 3 <= size && s.num_triangles() < kMaxTriangles; at += 3)
    for (size_t k = 0; k < 3; ++k) s.triangles.push_back(uint32_t(data[at + k] % n));
  o.vertices = 50;
  o.threads = 1;
  // A coarse sizing grid and fewer iterations: a run in a fraction of a
  // second under the sanitizers; every stage still runs.
  o.max_grid_nodes = 16 * 16 * 16;
  o.iterations = 10;
  o.gradation = flags & 1 ? 0.0 : 1.0;
  if (flags & 2) o.feature_angle = 0;
  o.seed = flags >> 2;
  return true;
}

}  // namespace vtm_fuzz
