// Compiled as part of vtm.cpp. The sizing field by fast marching (§3.3).
#include "sizing_field.h"

#include <algorithm>
#include <queue>
#include <cmath>
#include <limits>

#include "../../vtm.h"
#include "../util/kdtree.h"
#include "../util/parallel.h"

namespace vtm {

GridSpec make_grid(const double lo[3], const double hi[3], size_t target_nodes, size_t max_nodes) {
  constexpr int kMargin = 2;
  double extent[3];
  for (int k = 0; k < 3; ++k) extent[k] = std::max(hi[k] - lo[k], 0.0);
  const double longest = std::max({extent[0], extent[1], extent[2]});
  if (!(longest > 0) || !std::isfinite(longest))
    throw Error(Error::Code::BadInput, "the domain's bounding box is empty or not finite");
  target_nodes = std::max<size_t>(std::min(target_nodes, max_nodes), 64);
  // Start from the cell size that gives target_nodes for the box itself,
  // then shrink the count until margins included it fits the cap.
  double volume = 1;
  for (double e : extent) volume *= std::max(e, longest * 1e-3);
  double h = std::cbrt(volume / double(target_nodes));
  GridSpec g;
  for (;;) {
    size_t nodes = 1;
    for (int k = 0; k < 3; ++k) {
      g.n[k] = int(std::ceil(extent[k] / h)) + 1 + 2 * kMargin;
      nodes *= size_t(g.n[k]);
    }
    if (nodes <= max_nodes) break;
    h *= 1.05;
  }
  g.h = h;
  for (int k = 0; k < 3; ++k) {
    // Centre the box in the grid.
    const double span = h * (g.n[k] - 1);
    g.origin[k] = lo[k] - 0.5 * (span - extent[k]);
  }
  return g;
}

double SizingGrid::eval(const double p[3]) const {
  double t[3];
  int c[3];
  for (int k = 0; k < 3; ++k) {
    double u = (p[k] - grid.origin[k]) / grid.h;
    u = std::min(std::max(u, 0.0), double(grid.n[k] - 1));  // clamp to the grid's box
    c[k] = std::min(int(u), grid.n[k] - 2);
    t[k] = u - c[k];
  }
  double value = 0;
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        const double w = (dx ? t[0] : 1 - t[0]) * (dy ? t[1] : 1 - t[1]) * (dz ? t[2] : 1 - t[2]);
        value += w * mu[grid.index(c[0] + dx, c[1] + dy, c[2] + dz)];
      }
  return value;
}

// The samples that define mu: those not dominated by another sample t with
// lfs(t) + K |s - t| < lfs(s), found by a Dijkstra pass over the samples'
// nearest-neighbour graph. Dropping dominated samples leaves mu unchanged
// (a dominated sample never gives the minimum), and every remaining
// sample's region (an additively weighted Voronoi cell) then contains the
// sample and is star-shaped around it, which is what the march's
// propagation from the sample's cell relies on.
BoundarySizes undominated_samples(const BoundarySizes& all, double K) {
  const size_t n = all.size();
  constexpr int kGraph = 16;
  std::vector<double> value(all.lfs);
  std::vector<uint32_t> nb(kGraph * n);
  std::vector<float> nd(kGraph * n);
  {
    PointTree tree(all.xyz.data(), n);
    for (uint32_t s = 0; s < uint32_t(n); ++s) {
      uint32_t idx[kGraph + 1];
      double d2[kGraph + 1];
      const size_t got = tree.knn(&all.xyz[3 * size_t(s)], kGraph + 1, idx, d2);
      int c = 0;
      for (size_t a = 0; a < got && c < kGraph; ++a)
        if (idx[a] != s) {
          nb[kGraph * size_t(s) + size_t(c)] = idx[a];
          nd[kGraph * size_t(s) + size_t(c)] = float(std::sqrt(d2[a]));
          ++c;
        }
      for (; c < kGraph; ++c) {
        nb[kGraph * size_t(s) + size_t(c)] = s;
        nd[kGraph * size_t(s) + size_t(c)] = 0;
      }
    }
  }
  using Entry = std::pair<double, uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (uint32_t s = 0; s < uint32_t(n); ++s) queue.emplace(value[s], s);
  while (!queue.empty()) {
    const auto [v, s] = queue.top();
    queue.pop();
    if (v > value[s]) continue;
    for (int c = 0; c < kGraph; ++c) {
      const uint32_t t = nb[kGraph * size_t(s) + size_t(c)];
      const double w = v + K * double(nd[kGraph * size_t(s) + size_t(c)]);
      if (w < value[t]) {
        value[t] = w;
        queue.emplace(w, t);
      }
    }
  }
  BoundarySizes kept;
  for (size_t s = 0; s < n; ++s)
    if (!(value[s] < all.lfs[s])) {
      kept.xyz.insert(kept.xyz.end(), &all.xyz[3 * s], &all.xyz[3 * s] + 3);
      kept.lfs.push_back(all.lfs[s]);
    }
  return kept;
}

SizingGrid sizing_by_fast_marching(const GridSpec& grid, const BoundarySizes& all_samples, double K,
                                   std::vector<uint8_t> inside, const Canceller* cancel,
                                   unsigned threads) {
  if (all_samples.size() == 0)
    throw Error(Error::Code::Internal, "sizing field: no boundary samples");
  if (!(K >= 0) || !std::isfinite(K))
    throw Error(Error::Code::Usage, "the gradation K must be >= 0");
  const BoundarySizes samples = undominated_samples(all_samples, K);
  if (!(K >= 0) || !std::isfinite(K))
    throw Error(Error::Code::Usage, "the gradation K must be >= 0");
  const size_t M = grid.num_nodes();
  if (inside.size() != M)
    throw Error(Error::Code::Internal, "sizing field: inside flags do not match the grid");
  SizingGrid out;
  out.grid = grid;
  out.inside = std::move(inside);

  constexpr uint32_t kNoBuddy = 0xFFFFFFFFu;
  constexpr uint32_t kAbsent = 0xFFFFFFFFu;
  // A node's state in one record, as the march reads and writes all four
  // together: one cache miss per node instead of four (the grid is far
  // larger than the cache at 10^6 vertices). The march's arrays are freed
  // before the optimisation, whose peak the memory estimate covers.
  struct Node {
    float best;        // the smallest candidate value so far
    uint32_t buddy;    // its sample
    uint32_t where;    // heap position while queued, kAbsent before
    uint32_t offered;  // the sample whose close set (itself and its kClose
                       // nearest) a frozen neighbour last offered
  };
  std::vector<Node> node_state(
      M, Node{std::numeric_limits<float>::infinity(), kNoBuddy, kAbsent, kNoBuddy});
  // The frozen nodes, one bit each, apart from the records: about half the
  // neighbours a popped node looks at are frozen, and this array (M / 8
  // bytes) stays in cache where the records do not.
  std::vector<uint64_t> frozen((M + 63) / 64, 0);
  // An indexed 4-ary min-heap of nodes keyed by (best, node), the key kept
  // in the entry so that sifting compares within the heap. The pop order is
  // that total order, whatever the heap's shape: the field does not depend
  // on it.
  struct Entry {
    float key;
    uint32_t node;
  };
  std::vector<Entry> heap;
  auto before = [](const Entry& a, const Entry& b) {
    return a.key < b.key || (a.key == b.key && a.node < b.node);
  };
  auto place = [&](size_t pos, const Entry& e) {
    heap[pos] = e;
    node_state[e.node].where = uint32_t(pos);
  };
  auto sift_up = [&](size_t pos) {
    const Entry e = heap[pos];
    while (pos > 0 && before(e, heap[(pos - 1) / 4])) {
      place(pos, heap[(pos - 1) / 4]);
      pos = (pos - 1) / 4;
    }
    place(pos, e);
  };
  auto sift_down = [&](size_t pos) {
    const Entry e = heap[pos];
    const size_t size = heap.size();
    for (;;) {
      const size_t first = 4 * pos + 1;
      if (first >= size) break;
      size_t child = first;
      const size_t last = std::min(first + 4, size);
      for (size_t c = first + 1; c < last; ++c)
        if (before(heap[c], heap[child])) child = c;
      if (!before(heap[child], e)) break;
      place(pos, heap[child]);
      pos = child;
    }
    place(pos, e);
  };
  // Sample s's value at node, whose position is x.
  auto candidate = [&](const double* x, uint32_t s) {
    const double* p = &samples.xyz[3 * size_t(s)];
    const double d = std::sqrt((x[0] - p[0]) * (x[0] - p[0]) + (x[1] - p[1]) * (x[1] - p[1]) +
                               (x[2] - p[2]) * (x[2] - p[2]));
    return float(K * d + samples.lfs[s]);
  };
  // Offers sample s to the node, whose position is x; the node is not
  // frozen (the seeds come before any, offer_all tests the bitmap).
  auto offer = [&](size_t node, const double* x, uint32_t s) {
    Node& n = node_state[node];
    const float v = candidate(x, s);
    if (v < n.best || (v == n.best && s < n.buddy)) {
      n.best = v;
      n.buddy = s;
      if (n.where == kAbsent) {
        n.where = uint32_t(heap.size());
        heap.push_back(Entry{v, uint32_t(node)});
      } else {
        heap[n.where].key = v;
      }
      sift_up(n.where);
    }
  };
  // Each sample's kClose nearest other samples (or itself, when there are
  // too few).
  constexpr int kClose = 16;
  std::vector<uint32_t> close(kClose * samples.size());
  {
    PointTree tree(samples.xyz.data(), samples.size());
    parallel_for(samples.size(), threads, 8192, [&](size_t begin, size_t end) {
      for (uint32_t s = uint32_t(begin); s < uint32_t(end); ++s) {
        uint32_t idx[kClose + 1];
        double d2[kClose + 1];
        const size_t got = tree.knn(&samples.xyz[3 * size_t(s)], kClose + 1, idx, d2);
        int c = 0;
        for (size_t a = 0; a < got && c < kClose; ++a)
          if (idx[a] != s) close[kClose * size_t(s) + c++] = idx[a];
        while (c < kClose) close[kClose * size_t(s) + c++] = s;
      }
    });
  }
  // Seeds: the 8 nodes of the cell holding each sample (§3.3 starts from the
  // cells that meet the boundary; the samples cover the boundary densely).
  for (uint32_t s = 0; s < uint32_t(samples.size()); ++s) {
    int c[3];
    for (int k = 0; k < 3; ++k) {
      double u = (samples.xyz[3 * size_t(s) + k] - grid.origin[k]) / grid.h;
      c[k] = std::min(std::max(int(std::floor(u)), 0), grid.n[k] - 2);
    }
    for (int dz = 0; dz < 2; ++dz)
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          double x[3];
          grid.position(c[0] + dx, c[1] + dy, c[2] + dz, x);
          offer(grid.index(c[0] + dx, c[1] + dy, c[2] + dz), x, s);
        }
  }
  const size_t sx = 1, sy = size_t(grid.n[0]), sz = size_t(grid.n[0]) * size_t(grid.n[1]);
  for (size_t popped = 0; !heap.empty(); ++popped) {
    if ((popped & 65535) == 0) poll(cancel);
    const uint32_t node = heap[0].node;
    frozen[node >> 6] |= uint64_t(1) << (node & 63);
    const Entry last = heap.back();
    heap.pop_back();
    if (!heap.empty() && last.node != node) {
      place(0, last);
      sift_down(0);
    }
    const uint32_t s = node_state[node].buddy;
    const int i = int(node % sy), j = int((node / sy) % size_t(grid.n[1])), k = int(node / sz);
    // The sets of nodes that share a best sample can be thinner than a cell
    // (many samples with nearly equal values compete), so a 6-neighbour
    // path can leave such a set and re-enter it. Offering the buddy's
    // nearest samples along with the buddy lets the march find it again:
    // with the undominated samples and kClose = 16 the measured error
    // against the exact field stays below 0.5% on the real lfs of a box,
    // torus and sphere (tests/test_sizing_props.cpp), where kClose = 8
    // gave 1.5% on the box and the buddy alone 7%.
    const uint32_t* also = &close[kClose * size_t(s)];
    // The neighbour's position once for its 17 candidates (and none for a
    // frozen one): this loop is the whole cost of the march. Neighbouring
    // nodes mostly share their best sample, so a node is often offered the
    // same 17 again: that changes nothing (its value only decreases, ties
    // going to the smaller sample), and is skipped.
    auto offer_all = [&](size_t nb, int a, int b, int c) {
      if (frozen[nb >> 6] >> (nb & 63) & 1) return;
      Node& n = node_state[nb];
      if (n.offered == s) return;
      n.offered = s;
      double x[3];
      grid.position(a, b, c, x);
      offer(nb, x, s);
      for (int q = 0; q < kClose; ++q) offer(nb, x, also[q]);
    };
    if (i > 0) offer_all(node - sx, i - 1, j, k);
    if (i + 1 < grid.n[0]) offer_all(node + sx, i + 1, j, k);
    if (j > 0) offer_all(node - sy, i, j - 1, k);
    if (j + 1 < grid.n[1]) offer_all(node + sy, i, j + 1, k);
    if (k > 0) offer_all(node - sz, i, j, k - 1);
    if (k + 1 < grid.n[2]) offer_all(node + sz, i, j, k + 1);
  }
  out.mu.resize(M);
  for (size_t node = 0; node < M; ++node) out.mu[node] = node_state[node].best;
  return out;
}

struct ExactSizing::Impl {
  const BoundarySizes& samples;
  double K;
  double lfs_min;
  PointTree tree;
  Impl(const BoundarySizes& s, double k)
      : samples(s),
        K(k),
        lfs_min(*std::min_element(s.lfs.begin(), s.lfs.end())),
        tree(s.xyz.data(), s.size()) {}
};

ExactSizing::ExactSizing(const BoundarySizes& samples, double K) {
  if (samples.size() == 0) throw Error(Error::Code::Internal, "exact sizing: no boundary samples");
  impl_ = new Impl(samples, K);
}

ExactSizing::~ExactSizing() { delete impl_; }

double ExactSizing::eval(const double p[3]) const {
  const Impl& m = *impl_;
  if (m.K == 0) return m.lfs_min;
  // The nearest sample gives an upper bound U; a sample at distance d can
  // only do better if K d + lfs_min < U, so a radius search bounds the rest.
  double d2;
  const uint32_t s0 = m.tree.nearest(p, &d2);
  double best = m.K * std::sqrt(d2) + m.samples.lfs[s0];
  const double r = (best - m.lfs_min) / m.K;
  std::vector<std::pair<uint32_t, double>> near;
  m.tree.within(p, r * r * (1 + 1e-12), near);
  for (const auto& [s, e2] : near) best = std::min(best, m.K * std::sqrt(e2) + m.samples.lfs[s]);
  return best;
}

}  // namespace vtm
