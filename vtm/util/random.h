// The engine's one random generator: SplitMix64 (Steele, Lea, Flood 2014).
// Tiny, fast, and identical on every platform, which the determinism
// promise needs (the std:: distributions are not).
#pragma once

#include <cstdint>

namespace vtm {

// One SplitMix64 step: the output for state x (x advanced by the golden
// gamma, then mixed). Also a good 64-bit hash.
inline uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

struct SplitMix64 {
  uint64_t state;
  explicit SplitMix64(uint64_t seed) : state(seed) {}
  uint64_t next() {
    const uint64_t z = splitmix64(state);
    state += 0x9E3779B97F4A7C15ull;
    return z;
  }
  // Uniform in [0, 1), 53 random bits.
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }
};

}  // namespace vtm
