// The spatial insertion order: a permutation, deterministic, along a true
// Hilbert curve.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdlib>
#include <random>
#include <vector>

#include "delaunay/spatial_sort.h"

using vtm_delaunay::brio_hilbert_order;
using vtm_delaunay::hilbert_index;

namespace {

// n points uniform in the cube [lo, hi]^3, from a fixed seed.
std::vector<double> uniform_points(size_t n, uint64_t seed, double lo, double hi) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> xyz(3 * n);
  for (double& c : xyz) c = u(rng);
  return xyz;
}

}  // namespace

TEST_CASE("hilbert_index is a bijection whose consecutive cells are face neighbours") {
  for (int bits : {1, 2, 3, 4, 10}) {
    const uint32_t side = bits == 10 ? 16 : (1u << bits);  // for 10 bits, check a corner block
    const uint64_t cells = uint64_t(1) << (3 * bits);
    std::vector<std::pair<uint64_t, uint32_t>> seen;
    for (uint32_t x = 0; x < side; ++x)
      for (uint32_t y = 0; y < side; ++y)
        for (uint32_t z = 0; z < side; ++z) {
          uint64_t h = hilbert_index(x, y, z, bits);
          REQUIRE(h < cells);
          seen.push_back({h, (x << 20) | (y << 10) | z});
        }
    std::sort(seen.begin(), seen.end());
    for (size_t i = 1; i < seen.size(); ++i) CHECK(seen[i].first != seen[i - 1].first);
    if (bits == 10) continue;  // a corner block is not a contiguous index range
    REQUIRE(seen.size() == cells);
    for (size_t i = 1; i < seen.size(); ++i) {
      const uint32_t a = seen[i - 1].second, b = seen[i].second;
      int d = std::abs(int(a >> 20) - int(b >> 20)) +
              std::abs(int((a >> 10) & 1023) - int((b >> 10) & 1023)) +
              std::abs(int(a & 1023) - int(b & 1023));
      CHECK(d == 1);
    }
  }
}

TEST_CASE("brio_hilbert_order is a deterministic permutation with growing rounds") {
  const size_t n = 50000;
  const std::vector<double> xyz = uniform_points(n, 7, -1, 1);
  std::vector<uint32_t> a, b, c;
  brio_hilbert_order(xyz.data(), n, 1, a);
  brio_hilbert_order(xyz.data(), n, 1, b);
  brio_hilbert_order(xyz.data(), n, 2, c);
  CHECK(a == b);
  CHECK(a != c);
  std::vector<uint32_t> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  for (size_t i = 0; i < n; ++i) REQUIRE(sorted[i] == i);
  // Along the order, consecutive points are close: the mean step is far
  // below the mean distance of two random points (about 1.3 here).
  double step = 0;
  for (size_t i = n / 2 + 1; i < n; ++i) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
      double d = xyz[3 * a[i] + k] - xyz[3 * a[i - 1] + k];
      d2 += d * d;
    }
    step += std::sqrt(d2);
  }
  step /= double(n / 2 - 1);
  MESSAGE("mean step in the last round: " << step);
  CHECK(step < 0.1);
}

TEST_CASE("brio_hilbert_order handles tiny and degenerate inputs") {
  std::vector<uint32_t> order;
  brio_hilbert_order(nullptr, 0, 0, order);
  CHECK(order.empty());
  const double same[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
  brio_hilbert_order(same, 3, 0, order);
  std::sort(order.begin(), order.end());
  CHECK(order == std::vector<uint32_t>{0, 1, 2});
}

TEST_CASE("brio_hilbert_order: the same order, rounds and keys on 1, 2, 3 and 8 threads") {
  // 200,000 points: above the 65,536 where the passes split between threads.
  // Clustered, with many points sharing a curve cell (equal keys), so that
  // the stability of the sort between the threads' parts shows.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0, 0.02);
  const size_t n = 200000;
  std::vector<double> xyz(3 * n);
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) xyz[3 * i + k] = (i % 5) * 0.2 + g(rng);
  std::vector<uint32_t> order1, keys1;
  std::vector<size_t> rounds1;
  brio_hilbert_order(xyz.data(), n, 3, order1, &rounds1, &keys1, 1);
  REQUIRE(rounds1.size() >= 4);
  CHECK(rounds1.back() == n);
  for (unsigned threads : {2u, 3u, 8u}) {
    CAPTURE(threads);
    std::vector<uint32_t> order, keys;
    std::vector<size_t> rounds;
    brio_hilbert_order(xyz.data(), n, 3, order, &rounds, &keys, threads);
    CHECK(order == order1);
    CHECK(rounds == rounds1);
    CHECK(keys == keys1);
  }
  // Each round lists its points by increasing key, ties in index order.
  for (size_t r = 0, begin = 0; r < rounds1.size(); begin = rounds1[r++])
    for (size_t i = begin + 1; i < rounds1[r]; ++i) {
      const uint32_t a = order1[i - 1], b = order1[i];
      REQUIRE((keys1[a] < keys1[b] || (keys1[a] == keys1[b] && a < b)));
    }
}

TEST_CASE("hilbert_keys: the keys of brio_hilbert_order, without the rounds") {
  const size_t n = 5000;
  std::vector<double> xyz = uniform_points(n, 5, -3, 7);
  xyz[3 * 17] = xyz[3 * 18];  // a shared coordinate
  std::vector<uint32_t> order, brio_keys, keys;
  brio_hilbert_order(xyz.data(), n, 9, order, nullptr, &brio_keys);
  vtm_delaunay::hilbert_keys(xyz.data(), n, keys);
  CHECK(keys == brio_keys);
  // Spread over the curve, not all in one cell.
  CHECK(*std::max_element(keys.begin(), keys.end()) > (1u << 29));
  vtm_delaunay::hilbert_keys(xyz.data(), 0, keys);
  CHECK(keys.empty());
}
