// Compiled as part of vtm.cpp. Error-diffusion initial sampling (§3.4).
#include "initial_sampling.h"

#include <cmath>

#include "../../vtm.h"
#include "../util/format.h"
#include "../util/random.h"

namespace vtm {

namespace initial_sampling_detail {

double unit(uint64_t& state) {  // uniform in [0, 1)
  state = splitmix64(state);
  return double(state >> 11) * (1.0 / 9007199254740992.0);
}

}  // namespace initial_sampling_detail

std::vector<double> initial_sampling(const SizingGrid& field, size_t n, uint64_t seed,
                                     const std::function<bool(const double*)>& inside,
                                     const Canceller* cancel) {
  using namespace initial_sampling_detail;
  const GridSpec& g = field.grid;
  const double dv = g.h * g.h * g.h;
  double total = 0;
  for (size_t node = 0; node < g.num_nodes(); ++node)
    if (field.inside[node])
      total += dv / (double(field.mu[node]) * field.mu[node] * field.mu[node]);
  if (!(total > 0))
    throw Error(Error::Code::BadInput,
                format("no sizing grid node lies inside the domain: it is thinner than the grid's "
                       "cells (%d x %d x %d nodes, %.3g apart) everywhere; is a coordinate far "
                       "off, stretching the bounding box?",
                       g.n[0], g.n[1], g.n[2], g.h));
  const double scale = double(n) / total;

  std::vector<double> points;
  points.reserve(3 * n);
  double carry = 0;
  size_t placed = 0, inside_left = 0;
  for (size_t node = 0; node < g.num_nodes(); ++node) inside_left += field.inside[node];

  for (int k = 0; k < g.n[2]; ++k) {
    poll(cancel);
    const bool j_up = (k % 2) == 0;
    for (int jj = 0; jj < g.n[1]; ++jj) {
      const int j = j_up ? jj : g.n[1] - 1 - jj;
      const bool i_up = ((k * g.n[1] + jj) % 2) == 0;
      for (int ii = 0; ii < g.n[0]; ++ii) {
        const int i = i_up ? ii : g.n[0] - 1 - ii;
        const size_t node = g.index(i, j, k);
        if (!field.inside[node]) continue;
        --inside_left;
        const double mu = field.mu[node];
        const double want = scale * dv / (mu * mu * mu) + carry;
        // The last inside node takes exactly what is left.
        long long count =
            inside_left == 0 ? (long long)(n) - (long long)(placed) : (long long)std::llround(want);
        if (count < 0) count = 0;
        if (placed + size_t(count) > n) count = (long long)(n - placed);
        double residual = want - double(count);

        double x[3];
        g.position(i, j, k, x);
        for (long long c = 0; c < count; ++c) {
          uint64_t state = seed ^ splitmix64(node * 0x9E3779B97F4A7C15ull + uint64_t(c));
          double p[3] = {x[0], x[1], x[2]};
          for (int attempt = 0; attempt < 8; ++attempt) {
            double q[3];
            for (int a = 0; a < 3; ++a) q[a] = x[a] + (unit(state) - 0.5) * g.h;
            if (inside(q)) {
              p[0] = q[0], p[1] = q[1], p[2] = q[2];
              break;
            }
          }
          points.insert(points.end(), p, p + 3);
        }
        placed += size_t(count);

        // The residual goes to the next inside node along the path.
        carry = residual;
      }
    }
  }
  return points;
}

}  // namespace vtm
