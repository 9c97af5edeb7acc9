// Atomic access to plain array elements, for the rounds in zones of the
// Delaunay kernel: the tet flag bytes (which hold the tets' zones) and the
// vertices' incident-tet hints are plain arrays that one thread alone uses
// outside those rounds, at full speed.
#pragma once

#include <atomic>
#include <type_traits>

namespace vtm_delaunay::detail {

// x seen as a std::atomic<T>: same size and layout for these lock-free
// types, as every C++17 compiler lays them out.
template <class T>
std::atomic<T>& as_atomic(T& x) {
  static_assert(sizeof(std::atomic<T>) == sizeof(T) && std::atomic<T>::is_always_lock_free,
                "std::atomic<T> must be a plain, lock-free T");
  static_assert(std::is_integral<T>::value, "integral element types only");
  return reinterpret_cast<std::atomic<T>&>(x);
}

template <class T>
T load_relaxed(T& x) {
  return as_atomic(x).load(std::memory_order_relaxed);
}

template <class T>
void store_relaxed(T& x, T v) {
  as_atomic(x).store(v, std::memory_order_relaxed);
}

}  // namespace vtm_delaunay::detail
