// The memory a vtm::mesh run will need, estimated before anything is
// allocated for it, against Options::max_memory_bytes.
#pragma once

#include <cstddef>

#include "../vtm.h"

namespace vtm {

// The estimated peak of a run: per vertex of the budget, per node of the
// sizing grid and per input triangle, plus a fixed part. Measured on
// bunny00 (K = 1, /usr/bin/time -v): 121 MB at 20K vertices, 202 MB at 50K,
// i.e. 2.7 KB per vertex with the grid's 16 nodes per vertex then (8 now,
// which the grid term follows); 2.0 KB at 10^6 vertices (1.97 GB with 8,
// README, "Cost at scale"). The figures below round up.
struct MemoryEstimate {
  static constexpr double kBytesPerVertex = 4096;
  static constexpr double kBytesPerGridNode = 24;
  static constexpr double kBytesPerTriangle = 1024;
  static constexpr double kFixedBytes = 64e6;

  double vertices = 0, grid_nodes = 0, triangles = 0;
  double bytes() const {
    return kFixedBytes + kBytesPerVertex * vertices + kBytesPerGridNode * grid_nodes +
           kBytesPerTriangle * triangles;
  }
};

// Throws Error(Usage) when the estimate exceeds options.max_memory_bytes,
// naming what it would need; `what` says what asks for the vertices (e.g.
// "the budget of 1000000 vertices").
void check_memory(const MemoryEstimate& estimate, const Options& options, const char* what);

}  // namespace vtm
