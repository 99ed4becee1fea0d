#include "og/server/server.hpp"

#include <fmt/format.h>
#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <optional>
#include <map>
#include <condition_variable>
#include <fstream>
#include <sstream>
#include <thread>

#include <netdb.h>
#include <pthread.h>
#include <signal.h>
#include <netinet/in.h>
#include <netinet/tcp.h>

#include <sys/socket.h>

#include "connection_watchdog.hpp"
#include "og/core/error.hpp"

namespace og {

namespace fs = std::filesystem;
using nlohmann::json;

void ServerConfig::validate() const {
  configCheck(!host.empty(), "host must not be empty");
  configCheck(port >= 0 && port <= 65535, "port must be in 0..65535");
  configCheck(max_body_bytes >= 1024 && max_body_bytes <= 64u * 1024 * 1024,
              "max_body_bytes must be in 1 KiB..64 MiB");
  configCheck(threads >= 1 && threads <= 256, "threads must be in 1..256");
  configCheck(request_timeout_s > 0 && request_timeout_s <= 86400, "request_timeout_s must be in (0, 86400]");
  configCheck(connection_timeout_s > 0 && connection_timeout_s <= 86400,
              "connection_timeout_s must be in (0, 86400]");
}

std::string contentTypeFor(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".html" || ext == ".htm") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json" || ext == ".map") return "application/json";
  if (ext == ".txt") return "text/plain; charset=utf-8";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".ico") return "image/x-icon";
  if (ext == ".wasm") return "application/wasm";
  if (ext == ".woff2") return "font/woff2";
  return "application/octet-stream";
}

std::optional<fs::path> staticFile(const fs::path& root, const std::string& url_path) {
  if (root.empty() || url_path.empty() || url_path[0] != '/') return std::nullopt;
  if (url_path.find('\0') != std::string::npos || url_path.find('\\') != std::string::npos) return std::nullopt;
  fs::path rel;
  if (url_path == "/") {
    rel = "index.html";
  } else {
    std::size_t start = 1;
    while (start <= url_path.size()) {
      const std::size_t end = std::min(url_path.find('/', start), url_path.size());
      const std::string segment = url_path.substr(start, end - start);
      if (segment.empty() || segment == "." || segment == ".." || segment.find(':') != std::string::npos)
        return std::nullopt;
      rel /= segment;
      start = end + 1;
    }
  }
  std::error_code ec;
  const fs::path file = fs::canonical(root / rel, ec);
  if (ec) return std::nullopt;
  // The resolved file (symlinks followed) must still lie inside the root.
  const auto [r, f] = std::mismatch(root.begin(), root.end(), file.begin(), file.end());
  if (r != root.end() || f == file.end()) return std::nullopt;
  if (!fs::is_regular_file(file, ec)) return std::nullopt;
  return file;
}

namespace {

void sendJson(httplib::Response& res, int status, const std::string& body) {
  res.status = status;
  res.set_content(body, "application/json");
}
void sendError(httplib::Response& res, int status, const std::string& message) {
  // Messages may quote invalid UTF-8 of a bad request: replaced, not thrown on.
  sendJson(res, status, json{{"error", message}}.dump(-1, ' ', false, json::error_handler_t::replace));
}

/// Unknown query parameters are refused, naming the first.
void allowParams(const httplib::Request& req, std::initializer_list<const char*> allowed) {
  for (const auto& param : req.params) {
    const std::string& key = param.first;  // not a structured binding: clang 14 cannot capture one
    if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; }))
      throw RequestError(400, fmt::format("unknown parameter \"{}\"", key));
    if (req.get_param_value_count(key) > 1) throw RequestError(400, fmt::format("parameter \"{}\" given twice", key));
  }
}

json parseBody(const httplib::Request& req) {
  if (req.has_header("Content-Type")) {
    const std::string type = req.get_header_value("Content-Type");
    if (type.rfind("application/json", 0) != 0)
      throw RequestError(415, fmt::format("Content-Type must be application/json (got \"{}\")", type));
  }
  try {
    return json::parse(req.body);
  } catch (const json::exception& e) {  // parse errors, numbers out of range
    throw RequestError(400, std::string("malformed JSON: ") + e.what());
  }
}

/// Runs a handler, turning RequestError and other exceptions into JSON errors.
template <class F>
httplib::Server::Handler guarded(F f) {
  return [f](const httplib::Request& req, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    try {
      f(req, res);
    } catch (const RequestError& e) {
      sendError(res, e.status(), e.what());
    } catch (const json::exception& e) {
      sendError(res, 400, std::string("bad request: ") + e.what());
    } catch (const std::exception& e) {
      sendError(res, 500, std::string("internal error: ") + e.what());
    }
  };
}

}  // namespace

constexpr int kListenBacklog = 1024;  // pending connections the kernel queues (capped by somaxconn)

struct Server::Impl {
  const SceneService* service;
  ServerConfig config;
  fs::path static_root;  // canonical; empty when the folder does not exist
  httplib::Server http;
  int port = -1;
  int listen_socket = -1;  // set when httplib creates it (socket options callback)
  std::unique_ptr<ConnectionWatchdog> watchdog;  // while serving
  std::thread thread;
  std::atomic<bool> finished{false};

  void routes() {
    const SceneService& s = *service;
    http.Get("/api/graph", guarded([&s](const httplib::Request& req, httplib::Response& res) {
      allowParams(req, {});
      sendJson(res, 200, s.graphBody());
    }));
    http.Get(R"(/api/nodes/([^/]+)/leaves)", guarded([&s](const httplib::Request& req, httplib::Response& res) {
      allowParams(req, {});
      const std::string text = req.matches[1];
      if (text.empty() || text.size() > 10 || text.find_first_not_of("0123456789") != std::string::npos)
        throw RequestError(400, fmt::format("node id must be a non-negative integer (got \"{}\")", text));
      const std::uint64_t id = std::stoull(text);
      if (id > std::numeric_limits<std::uint32_t>::max()) throw RequestError(404, fmt::format("no node with id {}", id));
      const auto leaves = s.leavesJson(static_cast<std::uint32_t>(id));
      if (!leaves) throw RequestError(404, fmt::format("no node with id {}", id));
      sendJson(res, 200, leaves->dump());
    }));
    http.Get("/api/cloud", guarded([&s](const httplib::Request& req, httplib::Response& res) {
      allowParams(req, {"max_points"});
      const std::size_t n = req.has_param("max_points") ? parseMaxPoints(req.get_param_value("max_points"))
                                                        : kDefaultCloudPoints;
      res.set_content(s.cloudBytes(n), "application/octet-stream");
    }));
    http.Post("/api/query", guarded([&s](const httplib::Request& req, httplib::Response& res) {
      json body = parseBody(req);  // first: a form body would show up as parameters
      allowParams(req, {});
      sendJson(res, 200, s.query(body).dump());
    }));
    http.Post("/api/plan", guarded([&s](const httplib::Request& req, httplib::Response& res) {
      json body = parseBody(req);
      allowParams(req, {});
      sendJson(res, 200, s.plan(body).dump());
    }));
    const auto wrongMethod = guarded([](const httplib::Request& req, httplib::Response&) {
      throw RequestError(405, fmt::format("{} is not allowed on {}", req.method, req.path));
    });
    http.Get("/api/(query|plan)", wrongMethod);
    http.Get("/api/.*", guarded([](const httplib::Request& req, httplib::Response&) {
      throw RequestError(404, fmt::format("no API endpoint {}", req.path));
    }));
    http.Get("/.*", [this](const httplib::Request& req, httplib::Response& res) { serveStatic(req, res); });
    http.Post(".*", wrongMethod);
    http.Put(".*", wrongMethod);
    http.Patch(".*", wrongMethod);
    http.Delete(".*", wrongMethod);
    // Errors httplib answers itself (413 body too large, 400 bad request line) get a JSON body.
    http.set_error_handler(httplib::Server::HandlerWithResponse([](const httplib::Request&, httplib::Response& res) {
      if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
      const std::string message = res.status == 413   ? "request body too large"
                                  : res.status == 414 ? "request URI too long"
                                  : res.status == 404 ? "not found"
                                                      : fmt::format("HTTP error {}", res.status);
      sendError(res, res.status, message);
      return httplib::Server::HandlerResponse::Handled;
    }));
    http.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
      sendError(res, 500, "internal error");
    });
    http.set_post_routing_handler([](const httplib::Request&, httplib::Response& res) {
      res.set_header("X-Content-Type-Options", "nosniff");
    });
  }

  void serveStatic(const httplib::Request& req, httplib::Response& res) {
    const bool index = req.path == "/" || req.path == "/index.html";
    if (static_root.empty() && config.viewer) {
      if (index || req.path == "/viewer.js") {
        res.set_header("Cache-Control", "no-cache");
        if (index)
          res.set_content(config.viewer->index_html, "text/html; charset=utf-8");
        else
          res.set_content(config.viewer->viewer_js, "text/javascript; charset=utf-8");
        return;
      }
      sendError(res, 404, fmt::format("not found: {}", req.path));
      return;
    }
    const auto file = staticFile(static_root, req.path);
    if (!file) {
      if (index) {
        res.status = 503;
        res.set_content(fmt::format("The viewer is not built (no index.html in {}): run scripts/build-web, or "
                                    "give --static DIR. The JSON API is at /api/graph.\n",
                                    config.static_dir.string()),
                        "text/plain; charset=utf-8");
        return;
      }
      sendError(res, 404, fmt::format("not found: {}", req.path));
      return;
    }
    std::ifstream in(*file, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    if (!in) {
      sendError(res, 500, "cannot read " + req.path);
      return;
    }
    res.set_header("Cache-Control", "no-cache");
    res.set_content(bytes.str(), contentTypeFor(*file).c_str());
  }
};

Server::Server(const SceneService& service, ServerConfig config) : impl_(std::make_unique<Impl>()) {
  config.validate();
  impl_->service = &service;
  impl_->config = std::move(config);
  std::error_code ec;
  if (!impl_->config.static_dir.empty()) {
    const fs::path root = fs::canonical(impl_->config.static_dir, ec);
    if (!ec && fs::is_directory(root, ec)) impl_->static_root = root;
  }
  const int threads = impl_->config.threads;
  impl_->http.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  impl_->http.set_payload_max_length(impl_->config.max_body_bytes);
  impl_->http.set_keep_alive_timeout(2);
  // httplib's default adds SO_REUSEPORT, which would let a second server share the port: only
  // SO_REUSEADDR (a restart may bind while old connections linger), so a port in use is an error.
  impl_->http.set_socket_options([impl = impl_.get()](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    // Accepted sockets inherit it (Linux): without, a response written as headers + body waits
    // for the client's delayed ACK (Nagle), 40 ms per request.
    setsockopt(sock, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
    impl->listen_socket = sock;
  });
  impl_->routes();
}

Server::~Server() { stop(); }

int Server::bind() {
  if (impl_->port >= 0) return impl_->port;
  const ServerConfig& c = impl_->config;
  int port = -1;
  if (c.port == 0) {
    port = impl_->http.bind_to_any_port(c.host);
  } else if (impl_->http.bind_to_port(c.host, c.port)) {
    port = c.port;
  }
  if (port <= 0)
    throw InputError(fmt::format("cannot listen on {}:{} (address in use, or not an address of this machine)",
                                 c.host, c.port));
  // httplib listens with a backlog of 5: a burst of clients would see dropped SYNs and connect
  // only after the kernel's 1 s / 3 s retries. Listening again on Linux just raises the backlog.
  if (impl_->listen_socket >= 0) ::listen(impl_->listen_socket, kListenBacklog);
  impl_->port = port;
  return port;
}

void Server::run() {
  bind();
  impl_->watchdog = std::make_unique<ConnectionWatchdog>(impl_->port, impl_->config.request_timeout_s,
                                                         impl_->config.connection_timeout_s);
  impl_->http.listen_after_bind();
}

void Server::start() {
  bind();
  impl_->watchdog = std::make_unique<ConnectionWatchdog>(impl_->port, impl_->config.request_timeout_s,
                                                         impl_->config.connection_timeout_s);
  impl_->finished = false;
  impl_->thread = std::thread([this] {
    impl_->http.listen_after_bind();
    impl_->finished = true;
  });
  while (!impl_->http.is_running() && !impl_->finished) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

void Server::stop() {
  impl_->http.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
  impl_->watchdog.reset();
}

int Server::port() const noexcept { return impl_->port; }
std::string Server::url() const {
  const std::string& h = impl_->config.host;
  return fmt::format("http://{}:{}/", h.find(':') != std::string::npos ? "[" + h + "]" : h, impl_->port);
}
const ServerConfig& Server::config() const noexcept { return impl_->config; }

namespace {
sigset_t stopSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}
}  // namespace

void blockStopSignals() {
  const sigset_t set = stopSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

std::string waitForStopSignal() {
  const sigset_t set = stopSignals();
  int signal = 0;
  sigwait(&set, &signal);
  return signal == SIGINT ? "SIGINT" : "SIGTERM";
}

std::string describeServer(const SceneService& service, const ServerConfig& config) {
  std::string out = fmt::format("scene: {} nodes, {} edges, {} cloud points\n", service.graph().nodes.size(),
                                service.graph().edges.size(), service.cloud().size());
  out += "query: " +
         (service.canQuery() ? "on, text encoder " + service.encoderName() + " (" + service.encoderReason() + ")"
                             : "off (" + service.queryUnavailable() + ")") +
         "\nplan: " + (service.canPlan() ? "on" : "off (" + service.planUnavailable() + ")") + "\n";
  const std::filesystem::path index = config.static_dir / "index.html";
  if (config.viewer) return out + "viewer: compiled into the program\n";
  if (!std::filesystem::exists(index))
    return out + "viewer: not built (no " + index.string() + "): run scripts/build-web; the API still answers\n";
  return out + "viewer: " + config.static_dir.string() + "\n";
}

}  // namespace og
