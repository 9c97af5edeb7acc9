// Stopping a long computation from the caller's progress callback: the
// engine polls at cheap points of every long phase, and the first poll
// after the callback said stop throws Error(Cancelled) (on any thread).
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <thread>
#include <utility>

#include "../../vtm.h"

namespace vtm {

class Canceller {
 public:
  // Never cancels.
  Canceller() = default;
  // keep_going returns false to stop. It is asked only on the thread that
  // makes the Canceller, at most every kInterval; the other threads see
  // its answer.
  explicit Canceller(std::function<bool()> keep_going)
      : keep_going_(std::move(keep_going)), owner_(std::this_thread::get_id()) {}
  Canceller(const Canceller&) = delete;
  Canceller& operator=(const Canceller&) = delete;

  // Throws Error(Cancelled) once keep_going said stop.
  void poll() const {
    if (!keep_going_) return;
    if (!stopped_.load(std::memory_order_relaxed) && std::this_thread::get_id() == owner_) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_ >= kInterval) {
        last_ = now;
        if (!keep_going_()) stopped_.store(true, std::memory_order_relaxed);
      }
    }
    if (stopped_.load(std::memory_order_relaxed)) throw Error(Error::Code::Cancelled, "cancelled");
  }

 private:
  static constexpr std::chrono::milliseconds kInterval{20};
  std::function<bool()> keep_going_;
  std::thread::id owner_;
  mutable std::atomic<bool> stopped_{false};
  mutable std::chrono::steady_clock::time_point last_{};
};

// c->poll() when there is a Canceller.
inline void poll(const Canceller* c) {
  if (c) c->poll();
}

}  // namespace vtm
