#pragma once
// The HTTP server of `octree-graph serve`: the SceneService's JSON API and the viewer's static
// files (docs/server.md). cpp-httplib stays inside server.cpp.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "og/core/config.hpp"
#include "og/server/scene_service.hpp"
#include "og/server/viewer_assets.hpp"

namespace og {

/// Server settings. Loopback by default: nothing outside the machine can connect.
struct ServerConfig {
  std::string host = "127.0.0.1";
  int port = 8080;                       ///< 0: a free port chosen by the system
  std::filesystem::path static_dir;      ///< the viewer (index.html, viewer.js); empty: none
  /// The viewer served from memory (e.g. embeddedViewer()) when static_dir is empty: "/" and
  /// "/index.html" answer its index.html, "/viewer.js" its script.
  std::optional<ViewerFiles> viewer;
  std::size_t max_body_bytes = 64 * 1024;  ///< larger request bodies answer 413
  /// Worker threads: connections served at once (a slow client holds one until it is cut off).
  int threads = 128;
  /// A connection that has sent request bytes and had no answer for this long is shut down:
  /// a client trickling its headers or never finishing its body (httplib times out each read,
  /// not the request). Answers take milliseconds; the margin covers queueing under load.
  double request_timeout_s = 5.0;
  /// Any connection open longer than this is shut down (keep-alive connections live at most
  /// 5 requests + 2 s idle each).
  double connection_timeout_s = 60.0;

  template <class V>
  void fields(V& v) {
    v("host", host);
    v("port", port);
    v("max_body_bytes", max_body_bytes);
    v("threads", threads);
    v("request_timeout_s", request_timeout_s);
    v("connection_timeout_s", connection_timeout_s);
  }
  void validate() const;
};

/// What `serve` says at start-up: the scene's size, whether queries and plans are on (and why
/// not), and where the viewer comes from.
std::string describeServer(const SceneService& service, const ServerConfig& config);

/// Blocks SIGINT and SIGTERM in the calling thread and in every thread it starts from then on,
/// so that waitForStopSignal receives them; call it before Server::start.
void blockStopSignals();
/// Waits for SIGINT or SIGTERM after blockStopSignals; returns "SIGINT" or "SIGTERM".
std::string waitForStopSignal();

/// Serves one SceneService (which must outlive the server). Request handling is concurrent.
class Server {
 public:
  /// Throws ConfigError for an invalid config.
  Server(const SceneService& service, ServerConfig config);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Binds the socket and returns the port (the chosen one for port 0). Throws InputError when
  /// the address cannot be bound (in use, not local).
  int bind();
  /// Serves until stop() (binds first when bind() was not called). Blocks.
  void run();
  /// bind() and run() on a background thread; returns once the server accepts connections.
  void start();
  /// Stops serving (from any thread) and joins the background thread of start().
  void stop();

  int port() const noexcept;
  /// "http://HOST:PORT/".
  std::string url() const;
  const ServerConfig& config() const noexcept;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// Content-Type of a static file by extension (text/html; charset=utf-8, text/javascript, ...;
/// application/octet-stream for unknown ones).
std::string contentTypeFor(const std::filesystem::path& file);

/// The file under `root` (canonical) that a URL path names, or nullopt when the path leaves the
/// folder ("..", ".", empty or backslash segments, NUL, a symlink out) or names no regular file.
/// "/" names index.html.
std::optional<std::filesystem::path> staticFile(const std::filesystem::path& root, const std::string& url_path);

}  // namespace og
