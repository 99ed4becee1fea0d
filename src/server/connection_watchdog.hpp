#pragma once
// Ends connections that hold a worker without a request worth serving (private header).
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace og {

/// Shuts down connections to `port` that have sent request bytes and had no answer for longer
/// than `request_limit_s` (a client trickling its headers, a body that never ends: httplib
/// times out each read, not the request), and any connection open longer than
/// `connection_limit_s`. Scans the process's sockets (/proc/self/fd) a few times per second,
/// reading each one's byte counters (TCP_INFO), keyed by descriptor and peer so that a reused
/// descriptor starts anew. shutdown(), not close(): the blocked read returns and httplib closes
/// the descriptor itself.
class ConnectionWatchdog {
 public:
  ConnectionWatchdog(int port, double request_limit_s, double connection_limit_s);
  ~ConnectionWatchdog();
  ConnectionWatchdog(const ConnectionWatchdog&) = delete;
  ConnectionWatchdog& operator=(const ConnectionWatchdog&) = delete;

 private:
  using Clock = std::chrono::steady_clock;
  struct Seen {
    std::string peer;
    Clock::time_point opened;
    std::uint64_t sent = 0;              ///< bytes sent when last seen
    std::uint64_t received_answered = 0;  ///< bytes received up to the last answer
    std::optional<Clock::time_point> pending_since;  ///< request bytes unanswered since
  };
  std::string peerOf(int fd) const;
  void scan();
  void loop();

  int port_;
  double request_limit_, connection_limit_;
  std::map<int, Seen> seen_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace og
