// Compiled as part of vtm.cpp. Per-material target edge lengths on the
// sizing grid (material_sizes.h).
#include "material_sizes.h"

#include <algorithm>
#include <cmath>

#include "../util/format.h"
#include "../util/parallel.h"

namespace vtm {

namespace material_sizes_detail {

constexpr double kVerticesPerCubicEdge = 1.4142135623730951;  // sqrt(2), as the mesher's

// mu(x) <= mu(y) + K |x - y| over the 26 neighbours: one forward and one
// backward sweep, each looking at the 13 neighbours already visited.
void grade(SizingGrid& f, double K) {
  const GridSpec& g = f.grid;
  const int n0 = g.n[0], n1 = g.n[1], n2 = g.n[2];
  for (int dir = 1; dir >= -1; dir -= 2) {
    for (int kk = 0; kk < n2; ++kk)
      for (int jj = 0; jj < n1; ++jj)
        for (int ii = 0; ii < n0; ++ii) {
          const int i = dir > 0 ? ii : n0 - 1 - ii, j = dir > 0 ? jj : n1 - 1 - jj,
                    k = dir > 0 ? kk : n2 - 1 - kk;
          float& m = f.mu[g.index(i, j, k)];
          for (int dk = -1; dk <= 0; ++dk)
            for (int dj = -1; dj <= 1; ++dj)
              for (int di = -1; di <= 1; ++di) {
                // The 13 neighbours before (i, j, k) in this sweep's order.
                if (dk == 0 && (dj > 0 || (dj == 0 && di >= 0))) continue;
                const int a = i + dir * di, b = j + dir * dj, c = k + dir * dk;
                if (a < 0 || b < 0 || c < 0 || a >= n0 || b >= n1 || c >= n2) continue;
                const double d = g.h * std::sqrt(double(di * di + dj * dj + dk * dk));
                m = std::min(m, float(f.mu[g.index(a, b, c)] + K * d));
              }
        }
  }
}

}  // namespace material_sizes_detail

size_t apply_material_sizes(SizingGrid& field, const MaterialLabeler& labeler,
                            const std::vector<double>& sizes, size_t budget, double K, int threads,
                            const Canceller* cancel) {
  using namespace material_sizes_detail;
  const GridSpec& g = field.grid;
  const size_t nodes = g.num_nodes();
  // The size of every inside node's material (0: automatic).
  std::vector<float> size(nodes, 0.0f);
  parallel_for(size_t(g.n[1]) * size_t(g.n[2]), threads_or_all(threads), 8,
               [&](size_t lo, size_t hi) {
                 for (size_t line = lo; line < hi; ++line) {
                   poll(cancel);
                   const int j = int(line % size_t(g.n[1])), k = int(line / size_t(g.n[1]));
                   for (int i = 0; i < g.n[0]; ++i) {
                     const size_t node = g.index(i, j, k);
                     if (!field.inside[node]) continue;
                     double p[3];
                     g.position(i, j, k, p);
                     const int label = labeler.label(p);
                     if (label == 0)
                       size[node] = -1;  // on the boundary, outside by the labels' rule
                     else if (size_t(label) <= sizes.size())
                       size[node] = float(sizes[size_t(label - 1)]);
                   }
                 }
               });
  // A node inside the domain's flags but outside every material by the
  // labels (on the boundary: the two inside tests break the tie on
  // different surfaces) takes the size of its first labelled neighbour.
  {
    const std::vector<float> before = size;
    const int step[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (int k = 0; k < g.n[2]; ++k)
      for (int j = 0; j < g.n[1]; ++j)
        for (int i = 0; i < g.n[0]; ++i) {
          const size_t node = g.index(i, j, k);
          if (before[node] >= 0) continue;
          size[node] = 0;
          for (const auto& d : step) {
            const int a = i + d[0], b = j + d[1], e = k + d[2];
            if (a < 0 || b < 0 || e < 0 || a >= g.n[0] || b >= g.n[1] || e >= g.n[2]) continue;
            const size_t other = g.index(a, b, e);
            if (field.inside[other] && before[other] >= 0) {
              size[node] = before[other];
              break;
            }
          }
        }
  }
  const double dv = g.h * g.h * g.h, c = kVerticesPerCubicEdge / double(budget);
  double sized = 0;  // B, and whether some node is unsized
  bool unsized = false;
  for (size_t node = 0; node < nodes; ++node)
    if (field.inside[node]) {
      if (size[node] > 0)
        sized += dv / (double(size[node]) * size[node] * size[node]);
      else
        unsized = true;
    }
  if (!unsized) {  // every material sized: mu is the size itself
    for (size_t node = 0; node < nodes; ++node)
      if (size[node] > 0) field.mu[node] = size[node];
    grade(field, K > 0 ? K : 1.0);
    double mass = 0;
    for (size_t node = 0; node < nodes; ++node)
      if (field.inside[node])
        mass += dv / (double(field.mu[node]) * field.mu[node] * field.mu[node]);
    return std::max<size_t>(4, size_t(std::llround(kVerticesPerCubicEdge * mass)));
  }
  if (!(c * sized < 1))
    throw Error(Error::Code::Usage,
                format("the material sizes alone ask for about %.0f vertices, more than the "
                       "budget of %zu",
                       kVerticesPerCubicEdge * sized, budget));
  const std::vector<float> automatic = field.mu;
  for (int round = 0; round < 3; ++round) {
    poll(cancel);
    double mass = 0;  // A: the unsized nodes at the current field
    for (size_t node = 0; node < nodes; ++node)
      if (field.inside[node] && size[node] == 0)
        mass += dv / (double(field.mu[node]) * field.mu[node] * field.mu[node]);
    const double s = std::cbrt(c * mass / (1 - c * sized));
    for (size_t node = 0; node < nodes; ++node)
      field.mu[node] = size[node] > 0 ? float(size[node] / s) : automatic[node];
    grade(field, K > 0 ? K : 1.0);
  }
  return budget;
}

}  // namespace vtm
