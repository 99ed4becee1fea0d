#include "og/query/llm_client.hpp"

#include <httplib.h>

#include <chrono>
#include <stdexcept>

#include "og/core/error.hpp"

namespace og {
namespace {

// At most `limit` characters of a server's text, on one line.
std::string excerpt(std::string_view text, std::size_t limit = 200) {
  std::string out;
  for (char c : text.substr(0, limit)) out += (c == '\n' || c == '\r' || c == '\t') ? ' ' : c;
  if (text.size() > limit) out += "...";
  return out;
}

// The "error" message of an OpenAI-style error body, else an excerpt of the body.
std::string errorDetail(std::string_view body) {
  const auto json = nlohmann::json::parse(body.begin(), body.end(), nullptr, false);
  if (json.is_object()) {
    if (auto it = json.find("error"); it != json.end()) {
      if (it->is_string()) return it->get<std::string>();
      if (it->is_object()) {
        if (auto m = it->find("message"); m != it->end() && m->is_string())
          return m->get<std::string>();
      }
    }
    if (auto m = json.find("message"); m != json.end() && m->is_string())
      return m->get<std::string>();
  }
  return excerpt(body);
}

std::string statusHint(int status) {
  if (status == 401 || status == 403)
    return " (check the API key: OG_LLM_API_KEY or OPENAI_API_KEY)";
  if (status == 404)
    return " (check the endpoint, a base URL such as http://127.0.0.1:8080/v1, and the model name)";
  if (status == 429) return " (rate limited or out of quota)";
  return "";
}

}  // namespace

std::string_view llmErrorKindName(LlmErrorKind kind) {
  switch (kind) {
    case LlmErrorKind::NotConfigured: return "not configured";
    case LlmErrorKind::Connection: return "connection";
    case LlmErrorKind::Timeout: return "timeout";
    case LlmErrorKind::HttpStatus: return "http status";
    case LlmErrorKind::BadResponse: return "bad response";
    case LlmErrorKind::MalformedReply: return "malformed reply";
    case LlmErrorKind::InvalidPlan: return "invalid plan";
    case LlmErrorKind::Declined: return "declined";
  }
  return "?";
}

const std::string& ChatResult::content() const {
  if (!ok()) throw std::logic_error("ChatResult::content() on a failure: " + error().message);
  return std::get<std::string>(value_);
}

const LlmError& ChatResult::error() const {
  if (ok()) throw std::logic_error("ChatResult::error() on a success");
  return std::get<LlmError>(value_);
}

ChatResult chatContentFromResponse(std::string_view body) {
  const auto bad = [](const std::string& what) {
    return LlmError{LlmErrorKind::BadResponse,
                    "the server's answer is not a chat completion: " + what, 0};
  };
  const auto json = nlohmann::json::parse(body.begin(), body.end(), nullptr, false);
  if (json.is_discarded()) return bad("not JSON ('" + excerpt(body, 80) + "')");
  if (!json.is_object()) return bad("not a JSON object");
  if (auto it = json.find("error"); it != json.end() && !it->is_null())
    return bad("it reports an error: " + errorDetail(body));
  const auto choices = json.find("choices");
  if (choices == json.end() || !choices->is_array() || choices->empty()) return bad("no 'choices'");
  const auto& choice = (*choices)[0];
  if (!choice.is_object() || !choice.contains("message") || !choice["message"].is_object())
    return bad("no 'choices[0].message'");
  const auto& message = choice["message"];
  const auto content = message.find("content");
  if (content == message.end() || content->is_null()) {
    if (auto refusal = message.find("refusal"); refusal != message.end() && refusal->is_string())
      return LlmError{LlmErrorKind::Declined,
                      "the model refused: " + excerpt(refusal->get<std::string>()), 0};
    return std::string();  // an empty reply: the planner reports it and asks again
  }
  if (content->is_string()) return content->get<std::string>();
  if (content->is_array()) {  // [{"type": "text", "text": ...}, ...]
    std::string text;
    for (const auto& part : *content) {
      if (part.is_object() && part.contains("text") && part["text"].is_string())
        text += part["text"].get<std::string>();
    }
    return text;
  }
  return bad("'choices[0].message.content' is not text");
}

LlmClient::LlmClient(LlmConfig config) : config_(std::move(config)) {
  try {
    config_.validate();
  } catch (const ConfigError& e) {
    throw InputError("LLM configuration", e.what());
  }
  if (config_.configured()) endpoint_ = parseLlmEndpoint(config_.endpoint);
}

std::string LlmClient::url() const {
  return config_.configured() ? endpoint_.origin + endpoint_.path : std::string();
}

nlohmann::json LlmClient::requestBody(const std::vector<ChatMessage>& messages) const {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& m : messages) list.push_back({{"role", m.role}, {"content", m.content}});
  nlohmann::json body = {{"model", config_.model},
                         {"messages", std::move(list)},
                         {"temperature", config_.temperature},
                         {"stream", false}};
  if (config_.max_tokens > 0) body["max_tokens"] = config_.max_tokens;
  if (config_.json_mode) body["response_format"] = {{"type", "json_object"}};
  return body;
}

ChatResult LlmClient::chat(const std::vector<ChatMessage>& messages) const {
  if (!config_.configured())
    return LlmError{LlmErrorKind::NotConfigured,
                    "no LLM endpoint configured (set OG_LLM_ENDPOINT and OG_LLM_MODEL)", 0};
  httplib::Client client(endpoint_.origin);
  if (!client.is_valid()) {
    return LlmError{LlmErrorKind::Connection,
                    "cannot make an HTTP client for " + endpoint_.origin +
                        " (an unsupported host form, or https without cpp-httplib's OpenSSL "
                        "build)",
                    0};
  }
  const auto timeout =
      std::chrono::microseconds(static_cast<long long>(config_.timeout_seconds * 1e6));
  client.set_connection_timeout(timeout);
  client.set_read_timeout(timeout);
  client.set_write_timeout(timeout);
  client.set_keep_alive(false);
  httplib::Headers headers{{"Accept", "application/json"}};
  if (!config_.api_key.empty()) client.set_bearer_token_auth(config_.api_key);

  const std::string where = url();
  const auto start = std::chrono::steady_clock::now();
  const auto result =
      client.Post(endpoint_.path, headers, requestBody(messages).dump(), "application/json");
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (!result) {
    const httplib::Error error = result.error();
    // A receive timeout surfaces as a read error; the elapsed time tells them apart.
    if (error == httplib::Error::ConnectionTimeout ||
        (error == httplib::Error::Read && elapsed >= 0.9 * config_.timeout_seconds)) {
      return LlmError{LlmErrorKind::Timeout,
                      "no answer from " + where + " within " +
                          nlohmann::json(config_.timeout_seconds).dump() +
                          " s (timeout_seconds / OG_LLM_TIMEOUT)",
                      0};
    }
    if (error == httplib::Error::Connection) {
      return LlmError{LlmErrorKind::Connection,
                      "cannot connect to " + where + " (connection refused or host unreachable)",
                      0};
    }
    return LlmError{LlmErrorKind::Connection,
                    "request to " + where + " failed: " + httplib::to_string(error), 0};
  }
  const int status = result->status;
  if (status < 200 || status >= 300) {
    return LlmError{LlmErrorKind::HttpStatus,
                    "HTTP " + std::to_string(status) + " from " + where + ": " +
                        errorDetail(result->body) + statusHint(status),
                    status};
  }
  return chatContentFromResponse(result->body);
}

}  // namespace og
