#pragma once
// An ordered pipeline on the OpenMP threads: items are read and worked on ahead, in parallel,
// and consumed strictly in order. One parallel region for the whole run, so no thread spins
// between items; threads that have nothing to do sleep on a condition variable.
//
//   og::orderedPipeline<Work>(n, {.window = 8},
//       [&](std::size_t i) { return read(i); },            // in order when !parallel_read
//       [&](std::size_t i, Work& w) { compute(w); },       // in parallel
//       [&](std::size_t i, Work& w) { merge(w); });        // in order, one at a time
#include <omp.h>

#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <optional>
#include <vector>

namespace og {

/// How orderedPipeline runs.
struct PipelineOptions {
  std::size_t window = 0;      ///< items read but not yet consumed, at most (0 = 4 × threads)
  bool parallel_read = true;   ///< false: read(i) runs one at a time, in order of i
  /// 0 = omp_get_max_threads(). With 1 the region is inactive, so parallel regions inside the
  /// steps (and libraries using OpenMP, such as libtorch) still get every thread.
  int threads = 0;
};

/// Runs read(i) → T, then work(i, T&) and consume(i, T&) for every i in [0, n). consume sees
/// the items in order of i, one at a time (on any of the threads); memory is bounded by the
/// window. Results equal a serial loop's for any thread count. An exception from any step
/// stops the run and is rethrown once every thread has left; when several items fail, the
/// error of the smallest i is the one thrown, as in the serial loop.
template <class T, class Read, class Work, class Consume>
void orderedPipeline(std::size_t n, PipelineOptions options, Read&& read, Work&& work,
                     Consume&& consume) {
  if (n == 0) return;
  const int threads = options.threads > 0 ? options.threads : std::max(1, omp_get_max_threads());
  const std::size_t window =
      std::max<std::size_t>(1, options.window ? options.window : 4 * static_cast<std::size_t>(threads));
  struct Slot {
    std::optional<T> item;
    std::exception_ptr error;
    bool ready = false;
  };
  std::vector<Slot> slots(window);
  std::mutex mutex;
  std::condition_variable changed;
  std::size_t next_take = 0;      // next item to hand to a thread
  std::size_t next_read = 0;      // next item allowed to read (serial reads)
  std::size_t next_consume = 0;   // next item to consume
  bool consuming = false;
  bool stop = false;              // an item failed: no new items
  std::exception_ptr failure;
  std::size_t failure_at = n;

  const auto fail = [&](std::size_t i, std::exception_ptr e) {  // with the lock held
    if (i < failure_at) {
      failure_at = i;
      failure = e;
    }
    stop = true;
  };

#pragma omp parallel num_threads(threads)
  {
    std::unique_lock lock(mutex);
    for (;;) {
      if (stop) break;
      Slot& head = slots[next_consume % window];
      if (!consuming && next_consume < n && head.ready) {
        // Consume the next item in order.
        const std::size_t i = next_consume;
        consuming = true;
        if (head.error) {
          fail(i, head.error);
          break;
        }
        std::optional<T> item = std::move(head.item);
        head = Slot{};
        lock.unlock();
        std::exception_ptr error;
        try {
          consume(i, *item);
        } catch (...) {
          error = std::current_exception();
        }
        item.reset();
        lock.lock();
        consuming = false;
        if (error) fail(i, error);
        ++next_consume;
        changed.notify_all();
        continue;
      }
      if (next_take < n && next_take < next_consume + window) {
        // Read and work on the next item.
        const std::size_t i = next_take++;
        if (!options.parallel_read) {
          changed.wait(lock, [&] { return stop || next_read == i; });
          if (stop) break;
        }
        lock.unlock();
        std::optional<T> item;
        std::exception_ptr error;
        bool read_done = false;
        try {
          item.emplace(read(i));
          read_done = true;
          if (!options.parallel_read) {
            std::lock_guard g(mutex);
            ++next_read;
            changed.notify_all();
          }
          work(i, *item);
        } catch (...) {
          error = std::current_exception();
          item.reset();
        }
        lock.lock();
        if (!options.parallel_read && !read_done) {
          ++next_read;
        }
        Slot& s = slots[i % window];
        s.item = std::move(item);
        s.error = error;
        s.ready = true;
        changed.notify_all();
        continue;
      }
      if (next_consume >= n) break;
      changed.wait(lock);
    }
    changed.notify_all();
  }
  if (failure) std::rethrow_exception(failure);
}

}  // namespace og
