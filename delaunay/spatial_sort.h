// Spatial insertion order for incremental Delaunay construction.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace vtm_delaunay {

// Biased randomized insertion order (Amenta, Choi, Rote 2003) with a Hilbert
// curve order inside each round.
//
// Each point is drawn, by a hash of its index and `seed`, into the last
// round with probability 1/2, the round before with probability 1/4, and so
// on, down to a first round of a few hundred points. Each round is sorted
// along a 3D Hilbert curve through a 2^10 grid over the points' bounding
// cube. The random rounds keep the expected cost optimal on any input; the
// curve keeps consecutive points close, so point location walks stay short.
//
// Inputs:  xyz   3n doubles (finite), n points.
//          seed  shuffle seed; the same seed gives the same order.
// Output:  order, resized to n: a permutation of 0..n-1.
//          round_ends (if not null): where each round ends in order, the
//          last one at n.
//          keys (if not null): per point, its index along the curve; each
//          round lists its points by increasing key.
//          threads: how many threads compute it (at most 8; below 65,536
//          points, one); the order is the same on any count.
// Complexity: O(n) (radix sort on 36-bit keys), 32 bytes of scratch per point.
void brio_hilbert_order(const double* xyz, size_t n, uint64_t seed, std::vector<uint32_t>& order,
                        std::vector<size_t>* round_ends = nullptr,
                        std::vector<uint32_t>* keys = nullptr, unsigned threads = 1);

// Each point's index along the Hilbert curve of brio_hilbert_order (the
// 2^10 grid over the points' bounding cube), without the rounds: for other
// data that should be near in memory when near in space.
// Inputs:  xyz  3n doubles, n points.
// Output:  keys, resized to n: point i's index along the curve.
void hilbert_keys(const double* xyz, size_t n, std::vector<uint32_t>& keys);

// Index of the grid cell (x, y, z), each coordinate in [0, 2^bits), along
// the 3D Hilbert curve of that grid: a number in [0, 2^(3 bits)).
uint64_t hilbert_index(uint32_t x, uint32_t y, uint32_t z, int bits);

}  // namespace vtm_delaunay
