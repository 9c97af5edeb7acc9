// A pass of the Delaunay kernel split between threads: f(k) for k = 0 ..
// threads-1, each on its own thread (k = 0 on the calling one), for parts
// that write disjoint data. An exception of any part (bad_alloc) is
// rethrown once all have ended.
#pragma once

#include <exception>
#include <thread>
#include <vector>

namespace vtm_delaunay::detail {

template <class F>
void run_split(unsigned threads, F&& f) {
  std::vector<std::exception_ptr> errors(threads);
  auto part = [&](unsigned k) {
    try {
      f(k);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (unsigned k = 1; k < threads; ++k) pool.emplace_back(part, k);
  part(0u);
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace vtm_delaunay::detail
