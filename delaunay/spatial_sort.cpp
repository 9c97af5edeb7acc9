#include "spatial_sort.h"

#include <algorithm>
#include <cmath>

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

// Stable LSD radix sort on the low `key_bits` bits of the keys, 10 bits a pass.
void radix_sort(std::vector<KeyedIndex>& items, int key_bits) {
  constexpr int kDigitBits = 10;
  constexpr size_t kBuckets = size_t(1) << kDigitBits;
  std::vector<KeyedIndex> other(items.size());
  std::vector<size_t> count(kBuckets);
  for (int shift = 0; shift < key_bits; shift += kDigitBits) {
    std::fill(count.begin(), count.end(), 0);
    for (const KeyedIndex& it : items) ++count[(it.key >> shift) & (kBuckets - 1)];
    // A pass where every key has the same digit changes nothing: skip it.
    if (std::count(count.begin(), count.end(), items.size()) == 1) continue;
    size_t sum = 0;
    for (size_t& c : count) {
      size_t here = c;
      c = sum;
      sum += here;
    }
    for (const KeyedIndex& it : items) other[count[(it.key >> shift) & (kBuckets - 1)]++] = it;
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

void brio_hilbert_order(const double* xyz, size_t n, uint64_t seed, std::vector<uint32_t>& order,
                        std::vector<size_t>* round_ends, std::vector<uint32_t>* keys) {
  order.resize(n);
  if (round_ends) round_ends->clear();
  if (n == 0) return;

  // Bounding cube of the points, so the curve is not stretched.
  double lo[3] = {xyz[0], xyz[1], xyz[2]}, hi[3] = {xyz[0], xyz[1], xyz[2]};
  for (size_t i = 1; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], xyz[3 * i + k]);
      hi[k] = std::max(hi[k], xyz[3 * i + k]);
    }
  double side = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  const double cells = double(1u << kHilbertBits);
  // Guard a zero or overflowing extent: every point then falls in one cell.
  double scale = (side > 0 && std::isfinite(side)) ? cells / side : 0.0;

  // Rounds: each point goes to the last round with probability 1 - 1/r,
  // to the one before with probability (1 - 1/r)/r, and so on (r = 2^
  // kRoundBits), drawn by a hash of its index and the seed; the first round
  // takes what is left, at most about r kFirstRoundMax points. Drawing per
  // point instead of shuffling keeps every memory access sequential.
  int rounds = 1;
  while ((n >> (kRoundBits * rounds)) > kFirstRoundMax && rounds < 60 / kRoundBits) ++rounds;
  std::vector<KeyedIndex> items(n);
  for (size_t i = 0; i < n; ++i) {
    uint64_t state = seed ^ (0xD1B54A32D192ED03ull * (i + 1));
    const uint64_t draw = splitmix64(state) | (1ull << 62);  // caps the count
    int level = 0;  // trailing groups of kRoundBits zero bits
    while (((draw >> (kRoundBits * level)) & ((1u << kRoundBits) - 1)) == 0) ++level;
    const uint64_t round = uint64_t(std::max(0, rounds - 1 - level));
    const double* p = xyz + 3 * i;
    uint32_t c[3];
    for (int k = 0; k < 3; ++k) {
      double s = (p[k] - lo[k]) * scale;
      c[k] = s >= 1.0 ? uint32_t(std::min(s, cells - 1)) : 0u;  // also maps NaN to 0
    }
    items[i].key = (round << (3 * kHilbertBits)) | hilbert_index(c[0], c[1], c[2], kHilbertBits);
    items[i].index = uint32_t(i);
  }
  radix_sort(items, 3 * kHilbertBits + 6);
  for (size_t i = 0; i < n; ++i) order[i] = items[i].index;
  if (keys) {
    keys->resize(n);
    const uint64_t curve = (uint64_t(1) << (3 * kHilbertBits)) - 1;
    for (size_t i = 0; i < n; ++i) (*keys)[items[i].index] = uint32_t(items[i].key & curve);
  }
  if (round_ends) {
    for (size_t i = 1; i < n; ++i)
      if ((items[i].key >> (3 * kHilbertBits)) != (items[i - 1].key >> (3 * kHilbertBits)))
        round_ends->push_back(i);
    round_ends->push_back(n);
  }
}

}  // namespace vtm_delaunay
