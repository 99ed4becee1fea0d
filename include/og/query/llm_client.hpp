#pragma once
// A minimal OpenAI-compatible chat-completions client (POST {endpoint}/chat/completions),
// used by the LLM planner. Failures come back as values with a reason, never as exceptions.
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "og/query/llm_config.hpp"

namespace og {

/// One chat message: role "system", "user" or "assistant".
struct ChatMessage {
  std::string role;
  std::string content;
  bool operator==(const ChatMessage&) const = default;
};

/// What went wrong talking to the LLM or with what it said.
enum class LlmErrorKind {
  NotConfigured,   ///< no endpoint configured
  Connection,      ///< the server could not be reached (refused, unknown host, TLS failure)
  Timeout,         ///< no answer within timeout_seconds
  HttpStatus,      ///< the server answered with a non-2xx status
  BadResponse,     ///< a 2xx answer that is not a chat completion
  MalformedReply,  ///< the reply text holds no usable JSON object (after every retry)
  InvalidPlan,     ///< the JSON is not a valid query plan (after every retry)
  Declined,        ///< the model answered {"understood": false, "reason": ...}
};

/// "not configured", "connection", "timeout", "http status", "bad response",
/// "malformed reply", "invalid plan", "declined".
std::string_view llmErrorKindName(LlmErrorKind kind);

/// A failure with a message for people, e.g. "HTTP 401 from http://…/v1/chat/completions:
/// invalid api key (check the API key: OG_LLM_API_KEY or OPENAI_API_KEY)".
struct LlmError {
  LlmErrorKind kind = LlmErrorKind::Connection;
  std::string message;
  int http_status = 0;  ///< the status for HttpStatus, else 0
  bool operator==(const LlmError&) const = default;
};

/// The assistant's reply text, or the failure.
class ChatResult {
 public:
  ChatResult(std::string content) : value_(std::move(content)) {}  // NOLINT: implicit
  ChatResult(LlmError error) : value_(std::move(error)) {}         // NOLINT: implicit
  bool ok() const noexcept { return std::holds_alternative<std::string>(value_); }
  explicit operator bool() const noexcept { return ok(); }
  /// The reply content; throws std::logic_error on failure.
  const std::string& content() const;
  /// The failure; throws std::logic_error on success.
  const LlmError& error() const;

 private:
  std::variant<std::string, LlmError> value_;
};

/// Sends chat requests to the configured endpoint. chat() is const and thread-safe (one
/// connection per call).
class LlmClient {
 public:
  /// Validates the config (InputError when invalid); an unconfigured one is allowed and
  /// every chat() then fails with NotConfigured.
  explicit LlmClient(LlmConfig config);

  /// One chat completion: the first choice's message content.
  ChatResult chat(const std::vector<ChatMessage>& messages) const;

  /// The JSON body chat() posts: model, messages, temperature, and max_tokens /
  /// response_format when configured.
  nlohmann::json requestBody(const std::vector<ChatMessage>& messages) const;

  const LlmConfig& config() const noexcept { return config_; }
  /// The full chat-completions URL ("" when not configured).
  std::string url() const;

 private:
  LlmConfig config_;
  LlmEndpoint endpoint_;
};

/// The content of a chat-completion response body (choices[0].message.content; a list of
/// text parts is joined), or a BadResponse error saying what is missing.
ChatResult chatContentFromResponse(std::string_view body);

}  // namespace og
