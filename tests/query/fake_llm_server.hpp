#pragma once
// A fake OpenAI-compatible chat server on 127.0.0.1 for the LLM planner's tests: answers
// POST /v1/chat/completions as told and records every request.
#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "og/query/llm_config.hpp"

namespace og::llm_test {

using nlohmann::json;

struct Recorded {
  std::string path;
  json body;
  std::string authorization;  // "" when absent
  std::string content_type;
};

struct HttpReply {
  int status = 200;
  std::string body;
};

// A chat-completion response whose first choice says `content`.
inline std::string completion(const std::string& content) {
  return json{{"id", "chatcmpl-test"},
              {"object", "chat.completion"},
              {"model", "test-model"},
              {"choices",
               {{{"index", 0},
                 {"message", {{"role", "assistant"}, {"content", content}}},
                 {"finish_reason", "stop"}}}}}
      .dump();
}

// Answers POST /v1/chat/completions with reply(request index, request body); records every
// request. With hold, each request waits until the server is destroyed (for timeouts).
class FakeLlmServer {
 public:
  using Reply = std::function<HttpReply(int index, const json& body)>;

  explicit FakeLlmServer(Reply reply, bool hold = false) : reply_(std::move(reply)), hold_(hold) {
    server_.Post(
        "/v1/chat/completions", [this](const httplib::Request& req, httplib::Response& res) {
          int index = 0;
          const json body = json::parse(req.body, nullptr, false);
          {
            std::lock_guard lock(mutex_);
            requests_.push_back(
                {req.path, body,
                 req.has_header("Authorization") ? req.get_header_value("Authorization") : "",
                 req.get_header_value("Content-Type")});
            index = static_cast<int>(requests_.size()) - 1;
          }
          if (hold_) {
            std::unique_lock lock(mutex_);
            released_.wait_for(lock, std::chrono::seconds(10), [this] { return release_; });
          }
          const HttpReply answer = reply_(index, body);
          res.status = answer.status;
          res.set_content(answer.body, "application/json");
        });
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
  }

  ~FakeLlmServer() {
    {
      std::lock_guard lock(mutex_);
      release_ = true;
    }
    released_.notify_all();
    for (int i = 0; i < 5000 && !server_.is_running(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    server_.stop();
    thread_.join();
  }
  FakeLlmServer(const FakeLlmServer&) = delete;
  FakeLlmServer& operator=(const FakeLlmServer&) = delete;

  int port() const { return port_; }
  std::string endpoint() const { return "http://127.0.0.1:" + std::to_string(port_) + "/v1"; }
  std::vector<Recorded> requests() const {
    std::lock_guard lock(mutex_);
    return requests_;
  }

 private:
  Reply reply_;
  bool hold_;
  httplib::Server server_;
  int port_ = -1;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::condition_variable released_;
  bool release_ = false;
  std::vector<Recorded> requests_;
};

// Replies with the same content to every request.
inline FakeLlmServer::Reply always(const std::string& content) {
  return [content](int, const json&) { return HttpReply{200, completion(content)}; };
}

// Replies with contents[i] to request i (the last one after that).
inline FakeLlmServer::Reply inTurn(std::vector<std::string> contents) {
  return [contents](int i, const json&) {
    const auto k = std::min<std::size_t>(static_cast<std::size_t>(i), contents.size() - 1);
    return HttpReply{200, completion(contents[k])};
  };
}

inline LlmConfig configFor(const FakeLlmServer& server) {
  LlmConfig config;
  config.endpoint = server.endpoint();
  config.model = "test-model";
  config.timeout_seconds = 5;
  return config;
}

}  // namespace og::llm_test
