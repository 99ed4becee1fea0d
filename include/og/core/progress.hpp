#pragma once
// Progress lines for long work: stage, i/N, rate, ETA. Drawn only on a terminal, or handed to a
// callback (the Python module's progress bars).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <mutex>
#include <string>

namespace og {

/// Reports progress of one stage at a time. advance() is thread-safe. Output goes to a TTY only
/// (stderr by default) and never when quiet; a disabled reporter costs one atomic add per call.
class Progress {
 public:
  /// Called instead of drawing: the stage, steps done, steps in all (0 = unknown) and whether
  /// the stage has ended. At most every 100 ms per stage, plus its first and last call; from
  /// whichever thread advanced, one call at a time.
  using Callback = std::function<void(const std::string& stage, std::size_t done, std::size_t total, bool final)>;
  struct Options {
    bool quiet = false;
    std::FILE* stream = stderr;
    bool force = false;  ///< draw even when the stream is not a terminal (tests)
    Callback callback{};  ///< when set (and not quiet), receives every line instead of the stream
  };
  Progress() : Progress(Options{}) {}
  explicit Progress(Options options);
  /// A reporter that never draws.
  static Progress silent();

  /// Starts a stage of `total` steps (0 = unknown).
  void begin(std::string stage, std::size_t total);
  void advance(std::size_t steps = 1);
  /// Ends the stage, drawing its final line.
  void finish();
  bool enabled() const noexcept { return enabled_; }
  std::size_t done() const noexcept { return done_.load(); }

  /// "stage  i/N  rate/s  ETA" for the given numbers (exposed for tests).
  static std::string formatLine(const std::string& stage, std::size_t done, std::size_t total,
                                double seconds);

 private:
  void draw(bool final);
  bool enabled_ = false;
  std::FILE* stream_ = nullptr;
  Callback callback_;
  std::string stage_;
  std::size_t total_ = 0;
  std::atomic<std::size_t> done_{0};
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex draw_mutex_;
};

}  // namespace og
