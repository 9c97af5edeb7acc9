// The engine's parallel loop (vtm/util/parallel.h): every index exactly once,
// chunks of at least the grain, errors carried back to the caller.
#include <doctest/doctest.h>

#include <atomic>
#include <stdexcept>
#include <utility>
#include <vector>

#include "vtm/util/parallel.h"

TEST_CASE("parallel_for visits every index once, in chunks no smaller than the grain") {
  for (unsigned threads : {1u, 2u, 3u, 8u})
    for (size_t n : {size_t(0), size_t(1), size_t(7), size_t(1000), size_t(100003)})
      for (size_t grain : {size_t(1), size_t(16), size_t(4096)}) {
        std::vector<int> seen(n, 0);  // each index its own slot, as the engine's callers do
        std::atomic<size_t> chunks{0}, smallest{n};
        vtm::parallel_for(n, threads, grain, [&](size_t begin, size_t end) {
          chunks.fetch_add(1);
          size_t len = end - begin, s = smallest.load();
          while (len < s && !smallest.compare_exchange_weak(s, len)) {
          }
          for (size_t i = begin; i < end; ++i) ++seen[i];
        });
        size_t wrong = 0;
        for (size_t i = 0; i < n; ++i) wrong += seen[i] != 1;
        CHECK(wrong == 0);
        // More than one chunk only when the work has room for two grains;
        // then at most 4 per thread, none below the grain.
        if (threads == 1 || n < 2 * grain) {
          CHECK(chunks.load() == 1);
        } else {
          CHECK(chunks.load() <= 4 * threads);
          CHECK(smallest.load() >= grain);
        }
      }
}

TEST_CASE("parallel_for rethrows a chunk's exception after all chunks end") {
  std::atomic<size_t> done{0};
  CHECK_THROWS_AS(vtm::parallel_for(size_t(64), 2u, size_t(1),
                                    [&](size_t begin, size_t end) {
                                      if (begin == 0) throw std::runtime_error("first chunk");
                                      done.fetch_add(end - begin);
                                    }),
                  std::runtime_error);
  // The other chunks still ran to their end.
  CHECK(done.load() == 64 - 64 / 8);
}

TEST_CASE("parallel_ranges: contiguous parts that cover [0, n) once, no smaller than the grain") {
  for (unsigned threads : {1u, 2u, 3u, 8u})
    for (size_t n : {size_t(0), size_t(5), size_t(4095), size_t(8192), size_t(100000)}) {
      std::vector<std::pair<size_t, size_t>> parts(threads + 1, {0, 0});
      std::atomic<size_t> calls{0};
      vtm::parallel_ranges(n, threads, 4096, [&](size_t k, size_t lo, size_t hi) {
        REQUIRE(k < parts.size());
        parts[k] = {lo, hi};
        ++calls;
      });
      CAPTURE(threads);
      CAPTURE(n);
      const size_t m = calls.load();
      CHECK(m >= 1);
      CHECK(m <= std::max<size_t>(1, threads));
      size_t next = 0;
      for (size_t k = 0; k < m; ++k) {
        CHECK(parts[k].first == next);
        CHECK((m == 1 || parts[k].second - parts[k].first >= 4096));
        next = parts[k].second;
      }
      CHECK(next == n);
    }
}
