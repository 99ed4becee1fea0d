#pragma once
// Wall seconds of mapping's stages (internal to src/mapping): since(t) and the seconds summed
// over the threads of an ordered pipeline.
#include <chrono>
#include <mutex>

namespace og::mapping_detail {

using Clock = std::chrono::steady_clock;

inline double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

class ThreadSeconds {
 public:
  void add(Clock::time_point start) {
    const double dt = since(start);
    std::lock_guard g(mutex_);
    total_ += dt;
  }
  double total() const { return total_; }

 private:
  std::mutex mutex_;
  double total_ = 0;
};

}  // namespace og::mapping_detail
