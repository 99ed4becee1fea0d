#include "connection_watchdog.hpp"

#include <linux/tcp.h>  // tcp_info with the byte counters (glibc's lacks them)
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <filesystem>

namespace fs = std::filesystem;

namespace og {

ConnectionWatchdog::ConnectionWatchdog(int port, double request_limit_s, double connection_limit_s)
    : port_(port), request_limit_(request_limit_s), connection_limit_(connection_limit_s) {
  thread_ = std::thread([this] { loop(); });
}

ConnectionWatchdog::~ConnectionWatchdog() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

std::string ConnectionWatchdog::peerOf(int fd) const {
  sockaddr_storage local{}, peer{};
  socklen_t n = sizeof local;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &n) != 0) return {};
  int local_port = -1;
  if (local.ss_family == AF_INET) local_port = ntohs(reinterpret_cast<sockaddr_in*>(&local)->sin_port);
  else if (local.ss_family == AF_INET6) local_port = ntohs(reinterpret_cast<sockaddr_in6*>(&local)->sin6_port);
  if (local_port != port_) return {};
  n = sizeof peer;
  if (::getpeername(fd, reinterpret_cast<sockaddr*>(&peer), &n) != 0) return {};  // the listener
  char host[NI_MAXHOST], serv[NI_MAXSERV];
  if (::getnameinfo(reinterpret_cast<sockaddr*>(&peer), n, host, sizeof host, serv, sizeof serv,
                    NI_NUMERICHOST | NI_NUMERICSERV) != 0)
    return {};
  return std::string(host) + ":" + serv;
}

void ConnectionWatchdog::scan() {
  const auto now = Clock::now();
  const auto age = [&](Clock::time_point t) { return std::chrono::duration<double>(now - t).count(); };
  std::map<int, Seen> next;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc/self/fd", ec)) {
    const int fd = std::atoi(e.path().filename().string().c_str());
    const fs::path target = fs::read_symlink(e.path(), ec);
    if (ec || !target.string().starts_with("socket:")) continue;
    const std::string peer = peerOf(fd);
    if (peer.empty()) continue;
    tcp_info info{};
    socklen_t n = sizeof info;
    const bool counters = ::getsockopt(fd, IPPROTO_TCP, TCP_INFO, &info, &n) == 0 &&
                          n >= offsetof(tcp_info, tcpi_bytes_sent) + sizeof info.tcpi_bytes_sent;
    Seen s;
    if (const auto it = seen_.find(fd); it != seen_.end() && it->second.peer == peer) {
      s = it->second;
    } else {
      s.peer = peer;
      s.opened = now;
    }
    if (counters) {
      if (info.tcpi_bytes_sent > s.sent) {  // answered: what came before is served
        s.sent = info.tcpi_bytes_sent;
        s.received_answered = info.tcpi_bytes_received;
        s.pending_since.reset();
      }
      if (info.tcpi_bytes_received > s.received_answered && !s.pending_since) s.pending_since = now;
    }
    if (age(s.opened) > connection_limit_ || (s.pending_since && age(*s.pending_since) > request_limit_)) {
      ::shutdown(fd, SHUT_RDWR);
      continue;
    }
    next[fd] = std::move(s);
  }
  seen_ = std::move(next);
}

void ConnectionWatchdog::loop() {
  const double shortest = std::min(request_limit_, connection_limit_);
  const auto period = std::chrono::duration<double>(std::clamp(shortest / 4, 0.05, 1.0));
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    lock.unlock();
    scan();
    lock.lock();
    wake_.wait_for(lock, period, [this] { return stop_; });
  }
}

}  // namespace og
