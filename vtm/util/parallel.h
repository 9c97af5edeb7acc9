// A minimal parallel loop for the engine's data-parallel passes. Results
// must not depend on the thread count: callers only let each index write
// its own slots, and do any floating-point summation afterwards in index
// order, so a run is bit-identical on 1 or 8 threads.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace vtm {

// The number of threads the engine uses: the hardware's, at most 8.
inline unsigned engine_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return std::max(1u, std::min(8u, n));
}

// The thread count an option asks for: that many, or engine_threads() for
// 0 (the options' "all cores").
inline unsigned threads_or_all(long requested) {
  return requested > 0 ? unsigned(requested) : engine_threads();
}

// Calls body(begin, end) on contiguous chunks of [0, n), on up to `threads`
// threads (the calling one included); chunks are not smaller than `grain`.
// There are up to 4 chunks per thread, handed out in turn to whichever
// thread is free, so one slow chunk (e.g. samples that all need a walk) does
// not leave the other threads idle; which thread runs a chunk never changes
// what the chunk writes. The first exception thrown by a chunk (in chunk
// order) is rethrown after all have ended.
template <class Body>
void parallel_for(size_t n, unsigned threads, size_t grain, Body&& body) {
  const size_t most = n / std::max<size_t>(grain, 1);  // chunks of at least grain
  if (threads <= 1 || most <= 1) {
    body(size_t(0), n);
    return;
  }
  const size_t chunks = std::min<size_t>(most, 4 * size_t(threads));
  const size_t workers = std::min<size_t>(threads, chunks);
  std::vector<std::exception_ptr> errors(chunks);
  std::atomic<size_t> next{0};
  auto run = [&] {
    for (size_t c; (c = next.fetch_add(1, std::memory_order_relaxed)) < chunks;) {
      try {
        body(n * c / chunks, n * (c + 1) / chunks);
      } catch (...) {
        errors[c] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (size_t w = 1; w < workers; ++w) pool.emplace_back(run);
  run();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

// Calls body(k, lo, hi) once per part k of [0, n) split into `threads`
// contiguous ranges, each on its own thread. For scatters into per-vertex
// sums: each part scans all the items and adds only those of its own
// vertices, so every vertex sums its items in item order and the result is
// the same on any thread count.
template <class Body>
void parallel_ranges(size_t n, unsigned threads, size_t grain, Body&& body) {
  const size_t parts =
      std::max<size_t>(1, std::min<size_t>(threads, n / std::max<size_t>(grain, 1)));
  parallel_for(parts, unsigned(parts), 1, [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) body(k, n * k / parts, n * (k + 1) / parts);
  });
}

}  // namespace vtm
