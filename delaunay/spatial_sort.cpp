#include "spatial_sort.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "split_run.h"

namespace vtm_delaunay {

namespace {

constexpr int kHilbertBits = 10;  // 2^10 cells per axis is plenty for locality
constexpr size_t kFirstRoundMax = 256;
// log2 of the ratio between consecutive round sizes.
constexpr int kRoundBits = 3;

uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

struct KeyedIndex {
  uint64_t key;
  uint32_t index;
};

// Stable LSD radix sort on the low `key_bits` bits of the keys, 12 bits a
// pass, on `threads` threads: each counts, then places, its own contiguous
// part of the items, after the parts before it within each digit. The
// order is the one-thread order.
void radix_sort(std::vector<KeyedIndex>& items, int key_bits, unsigned threads) {
  constexpr int kDigitBits = 12;
  constexpr size_t kBuckets = size_t(1) << kDigitBits;
  const size_t n = items.size();
  auto part = [&](unsigned k) { return std::make_pair(n * k / threads, n * (k + 1) / threads); };
  std::vector<KeyedIndex> other(n);
  std::vector<size_t> count(threads * kBuckets);  // thread k's counts at k * kBuckets
  for (int shift = 0; shift < key_bits; shift += kDigitBits) {
    std::fill(count.begin(), count.end(), 0);
    detail::run_split(threads, [&](unsigned k) {
      size_t* c = &count[k * kBuckets];
      const auto [a, b] = part(k);
      for (size_t i = a; i < b; ++i) ++c[(items[i].key >> shift) & (kBuckets - 1)];
    });
    // Where each thread's items of each digit go: digit-major, then thread.
    size_t sum = 0;
    bool one_digit = false;  // every key has the same digit: the pass changes nothing
    for (size_t d = 0; d < kBuckets; ++d) {
      const size_t before = sum;
      for (unsigned k = 0; k < threads; ++k) {
        const size_t here = count[k * kBuckets + d];
        count[k * kBuckets + d] = sum;
        sum += here;
      }
      one_digit |= sum - before == n;
    }
    if (one_digit) continue;
    detail::run_split(threads, [&](unsigned k) {
      size_t* c = &count[k * kBuckets];
      const auto [a, b] = part(k);
      for (size_t i = a; i < b; ++i)
        other[c[(items[i].key >> shift) & (kBuckets - 1)]++] = items[i];
    });
    items.swap(other);
  }
}

}  // namespace

// Spreads the low 10 bits of x so that bit i lands at bit 3i.
uint64_t spread_by_3(uint64_t x) {
  x &= 0x3FF;
  x = (x | (x << 16)) & 0x030000FF;
  x = (x | (x << 8)) & 0x0300F00F;
  x = (x | (x << 4)) & 0x030C30C3;
  x = (x | (x << 2)) & 0x09249249;
  return x;
}

// Skilling's method ("Programming the Hilbert curve", 2004): undo the
// excess work of the inverse transform on the coordinates, Gray-encode, then
// interleave the bits of the "transposed" index, most significant first.
// Written without data-dependent branches: they would mispredict on almost
// every bit.
uint64_t hilbert_index(uint32_t x, uint32_t y, uint32_t z, int bits) {
  uint32_t X[3] = {x, y, z};
  const uint32_t top = 1u << (bits - 1);
  for (uint32_t q = top; q > 1; q >>= 1) {
    const uint32_t low = q - 1;
    for (int i = 0; i < 3; ++i) {
      // Bit set: invert the low bits of axis 0; clear: exchange the low bits
      // of axes 0 and i.
      const uint32_t set = 0u - ((X[i] & q) != 0);
      const uint32_t t = (X[0] ^ X[i]) & low & ~set;
      X[0] ^= (low & set) | t;
      X[i] ^= t;
    }
  }
  X[1] ^= X[0];
  X[2] ^= X[1];
  uint32_t t = 0;
  for (uint32_t q = top; q > 1; q >>= 1) t ^= (q - 1) & (0u - ((X[2] & q) != 0));
  for (uint32_t& c : X) c ^= t;
  if (bits == 10) return (spread_by_3(X[0]) << 2) | (spread_by_3(X[1]) << 1) | spread_by_3(X[2]);
  uint64_t h = 0;
  for (int b = bits - 1; b >= 0; --b)
    for (int i = 0; i < 3; ++i) h = (h << 1) | ((X[i] >> b) & 1u);
  return h;
}

namespace {

// The 2^kHilbertBits grid over the points' bounding cube (a cube, so the
// curve is not stretched), and a point's index along the curve through it.
struct CurveGrid {
  double lo[3];
  double scale;
  uint64_t key(const double* p) const {
    const double cells = double(1u << kHilbertBits);
    uint32_t c[3];
    for (int j = 0; j < 3; ++j) {
      const double s = (p[j] - lo[j]) * scale;
      c[j] = s >= 1.0 ? uint32_t(std::min(s, cells - 1)) : 0u;  // also maps NaN to 0
    }
    return hilbert_index(c[0], c[1], c[2], kHilbertBits);
  }
};

// n >= 1 points, their bounding box on `threads` threads.
CurveGrid curve_grid(const double* xyz, size_t n, unsigned threads) {
  auto part = [&](unsigned k) { return std::make_pair(n * k / threads, n * (k + 1) / threads); };
  std::vector<std::array<double, 6>> boxes(threads);
  detail::run_split(threads, [&](unsigned k) {
    const auto [a, b] = part(k);
    std::array<double, 6>& box = boxes[k];
    for (int j = 0; j < 3; ++j) box[j] = box[3 + j] = xyz[3 * a + j];
    for (size_t i = a + 1; i < b; ++i)
      for (int j = 0; j < 3; ++j) {
        box[j] = std::min(box[j], xyz[3 * i + j]);
        box[3 + j] = std::max(box[3 + j], xyz[3 * i + j]);
      }
  });
  CurveGrid grid;
  double hi[3] = {boxes[0][3], boxes[0][4], boxes[0][5]};
  for (int j = 0; j < 3; ++j) grid.lo[j] = boxes[0][j];
  for (unsigned k = 1; k < threads; ++k)
    for (int j = 0; j < 3; ++j) {
      grid.lo[j] = std::min(grid.lo[j], boxes[k][j]);
      hi[j] = std::max(hi[j], boxes[k][3 + j]);
    }
  const double side = std::max({hi[0] - grid.lo[0], hi[1] - grid.lo[1], hi[2] - grid.lo[2]});
  // Guard a zero or overflowing extent: every point then falls in one cell.
  grid.scale = (side > 0 && std::isfinite(side)) ? double(1u << kHilbertBits) / side : 0.0;
  return grid;
}

}  // namespace

void hilbert_keys(const double* xyz, size_t n, std::vector<uint32_t>& keys) {
  keys.resize(n);
  if (n == 0) return;
  const CurveGrid grid = curve_grid(xyz, n, 1);
  for (size_t i = 0; i < n; ++i) keys[i] = uint32_t(grid.key(xyz + 3 * i));
}

void brio_hilbert_order(const double* xyz, size_t n, uint64_t seed, std::vector<uint32_t>& order,
                        std::vector<size_t>* round_ends, std::vector<uint32_t>* keys,
                        unsigned threads) {
  order.resize(n);
  if (round_ends) round_ends->clear();
  if (n == 0) return;
  threads = n < 65536 ? 1u : std::max(1u, std::min(threads, 8u));
  auto part = [&](unsigned k) { return std::make_pair(n * k / threads, n * (k + 1) / threads); };

  const CurveGrid grid = curve_grid(xyz, n, threads);

  // Rounds: each point goes to the last round with probability 1 - 1/r,
  // to the one before with probability (1 - 1/r)/r, and so on (r = 2^
  // kRoundBits), drawn by a hash of its index and the seed; the first round
  // takes what is left, at most about r kFirstRoundMax points. Drawing per
  // point instead of shuffling keeps every memory access sequential.
  int rounds = 1;
  while ((n >> (kRoundBits * rounds)) > kFirstRoundMax && rounds < 60 / kRoundBits) ++rounds;
  std::vector<KeyedIndex> items(n);
  detail::run_split(threads, [&](unsigned k) {
    const auto [a, b] = part(k);
    for (size_t i = a; i < b; ++i) {
      uint64_t state = seed ^ (0xD1B54A32D192ED03ull * (i + 1));
      const uint64_t draw = splitmix64(state) | (1ull << 62);  // caps the count
      int level = 0;  // trailing groups of kRoundBits zero bits
      while (((draw >> (kRoundBits * level)) & ((1u << kRoundBits) - 1)) == 0) ++level;
      const uint64_t round = uint64_t(std::max(0, rounds - 1 - level));
      items[i].key = (round << (3 * kHilbertBits)) | grid.key(xyz + 3 * i);
      items[i].index = uint32_t(i);
    }
  });
  radix_sort(items, 3 * kHilbertBits + 6, threads);
  const uint64_t curve = (uint64_t(1) << (3 * kHilbertBits)) - 1;
  if (keys) keys->resize(n);
  detail::run_split(threads, [&](unsigned k) {
    const auto [a, b] = part(k);
    for (size_t i = a; i < b; ++i) {
      order[i] = items[i].index;
      if (keys) (*keys)[items[i].index] = uint32_t(items[i].key & curve);
    }
  });
  if (round_ends) {
    for (size_t i = 1; i < n; ++i)
      if ((items[i].key >> (3 * kHilbertBits)) != (items[i - 1].key >> (3 * kHilbertBits)))
        round_ends->push_back(i);
    round_ends->push_back(n);
  }
}

}  // namespace vtm_delaunay
