// Slow clients cannot hold the server's workers: a connection whose request stays unanswered
// longer than request_timeout_s (it trickles its headers byte by byte, or never finishes its
// body) is shut down, as is any connection open longer than connection_timeout_s; meanwhile
// and afterwards normal requests are answered.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "og/core/error.hpp"
#include "og/server/server.hpp"
#include "server_fixtures.hpp"

#include <httplib.h>

namespace og {
namespace {

using Clock = std::chrono::steady_clock;

int connectTo(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

/// Sends `text` one byte every `gap` until the server ends the connection; returns how long
/// that took (or `give_up` when it never did).
double trickleUntilClosed(int port, const std::string& text, std::chrono::milliseconds gap, double give_up) {
  const int fd = connectTo(port);
  if (fd < 0) return -1;
  const auto t0 = Clock::now();
  std::size_t i = 0;
  while (std::chrono::duration<double>(Clock::now() - t0).count() < give_up) {
    const char c = text[i++ % text.size()];
    if (::send(fd, &c, 1, MSG_NOSIGNAL) != 1) break;
    char buf[512];
    const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n == 0) break;  // closed by the server
    std::this_thread::sleep_for(gap);
  }
  ::close(fd);
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

TEST(ServerSlowClients, TricklersAndUnfinishedBodiesAreCutOffAndOthersAreServed) {
  ServerConfig config;
  config.port = 0;
  config.threads = 2;  // fewer workers than slow clients
  config.request_timeout_s = 1.0;
  Server server(server_test::studyService(), config);
  server.start();
  const int port = server.port();

  // Four clients trickle request headers (never ending: no blank line) a byte every 100 ms,
  // well inside httplib's per-read timeout.
  std::vector<std::thread> slow;
  std::vector<double> closed_after(4, 0.0);
  for (int k = 0; k < 4; ++k)
    slow.emplace_back([&, k] {
      closed_after[k] = trickleUntilClosed(port, "GET /api/graph HTTP/1.1\r\nX-Slow: aaaaaaaaaaaaaaaaaaaa", std::chrono::milliseconds(100), 8.0);
    });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // A normal request while every worker is held: answered once the tricklers are cut off.
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(10, 0);
  const auto t0 = Clock::now();
  auto r = c.Get("/api/graph");
  const double waited = std::chrono::duration<double>(Clock::now() - t0).count();
  for (auto& t : slow) t.join();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_LT(waited, 4.0);
  for (double s : closed_after) {
    EXPECT_GT(s, 0.8);  // not before the limit
    EXPECT_LT(s, 3.0);  // but soon after it (the limit + the scan period)
  }

  // A body that never comes: Content-Length 1000, 10 bytes sent, then nothing.
  const int fd = connectTo(port);
  ASSERT_GE(fd, 0);
  const std::string head =
      "POST /api/query HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 1000\r\n\r\n{\"text\": \"";
  ASSERT_EQ(::send(fd, head.data(), head.size(), MSG_NOSIGNAL), static_cast<ssize_t>(head.size()));
  const auto t1 = Clock::now();
  char buf[256];
  timeval tv{6, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  while (::recv(fd, buf, sizeof buf, 0) > 0) {
  }
  const double body_wait = std::chrono::duration<double>(Clock::now() - t1).count();
  ::close(fd);
  EXPECT_LT(body_wait, 3.0);
  // Still serving, and malformed requests still get their 4xx.
  EXPECT_EQ(c.Get("/api/graph")->status, 200);
  EXPECT_EQ(c.Post("/api/query", "{\"text\": 12}", "application/json")->status, 400);
  EXPECT_EQ(c.Post("/api/query", std::string(70 * 1024, ' '), "application/json")->status, 413);
  server.stop();
}

TEST(ServerSlowClients, AnIdleKeepAliveConnectionIsNotARequestAndLivesToItsLimit) {
  ServerConfig config;
  config.port = 0;
  config.request_timeout_s = 0.3;
  config.connection_timeout_s = 1.5;
  Server server(server_test::studyService(), config);
  server.start();
  // One answered request, then silence: not awaiting an answer, so only the connection limit
  // (or httplib's 2 s keep-alive) ends it.
  const int fd = connectTo(server.port());
  ASSERT_GE(fd, 0);
  const std::string get = "GET /api/graph HTTP/1.1\r\nHost: x\r\n\r\n";
  ASSERT_EQ(::send(fd, get.data(), get.size(), MSG_NOSIGNAL), static_cast<ssize_t>(get.size()));
  timeval tv{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  char buf[4096];
  ASSERT_GT(::recv(fd, buf, sizeof buf, 0), 0);
  const auto t0 = Clock::now();
  while (::recv(fd, buf, sizeof buf, 0) > 0) {
  }
  const double lived = std::chrono::duration<double>(Clock::now() - t0).count();
  ::close(fd);
  EXPECT_GT(lived, 1.0);  // not cut off as a slow request after 0.3 s
  EXPECT_LT(lived, 3.5);
  server.stop();
}

TEST(ServerSlowClients, TheLimitsAreValidated) {
  ServerConfig c;
  c.connection_timeout_s = 0;
  EXPECT_THROW(c.validate(), ConfigError);
  c = {};
  c.request_timeout_s = -1;
  EXPECT_THROW(c.validate(), ConfigError);
  c.request_timeout_s = 5;
  EXPECT_NO_THROW(c.validate());
}

}  // namespace
}  // namespace og
