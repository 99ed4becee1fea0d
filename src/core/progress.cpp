#include "og/core/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>

namespace og {

Progress::Progress(Options options) : stream_(options.stream), callback_(std::move(options.callback)) {
  enabled_ = !options.quiet &&
             (callback_ || (stream_ != nullptr && (options.force || ::isatty(::fileno(stream_)) == 1)));
}

Progress Progress::silent() { return Progress(Options{.quiet = true}); }

void Progress::begin(std::string stage, std::size_t total) {
  std::lock_guard lock(draw_mutex_);
  stage_ = std::move(stage);
  total_ = total;
  done_ = 0;
  start_ = last_draw_ = std::chrono::steady_clock::now();
  if (enabled_) draw(false);
}

void Progress::advance(std::size_t steps) {
  done_.fetch_add(steps, std::memory_order_relaxed);
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < std::chrono::milliseconds(100)) return;
  std::unique_lock lock(draw_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  last_draw_ = now;
  draw(false);
}

void Progress::finish() {
  if (!enabled_) return;
  std::lock_guard lock(draw_mutex_);
  draw(true);
}

std::string Progress::formatLine(const std::string& stage, std::size_t done, std::size_t total,
                                 double seconds) {
  const double rate = seconds > 0 ? static_cast<double>(done) / seconds : 0.0;
  std::string line = fmt::format("{:<12} {}", stage, done);
  if (total > 0) line += fmt::format("/{} ({:3.0f}%)", total, 100.0 * done / total);
  line += fmt::format("  {:.1f}/s", rate);
  if (total > 0 && done < total && rate > 0) {
    const auto eta = static_cast<long long>(std::ceil((total - done) / rate));
    line += fmt::format("  ETA {}:{:02d}", eta / 60, eta % 60);
  } else {
    line += fmt::format("  {:.1f} s", seconds);
  }
  return line;
}

void Progress::draw(bool final) {
  if (callback_) {
    callback_(stage_, done_.load(), total_, final);
    return;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::string line = formatLine(stage_, done_.load(), total_, seconds);
  std::fprintf(stream_, "\r\033[K%s%s", line.c_str(), final ? "\n" : "");
  std::fflush(stream_);
}

}  // namespace og
