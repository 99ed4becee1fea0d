#pragma once
// Where the LLM planner's OpenAI-compatible chat-completions endpoint is and how to call it:
// from a JSON config file, overridden by environment variables. Guide: docs/llm-planner.md.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "og/core/config.hpp"

namespace og {

/// An endpoint split for an HTTP client: "http://127.0.0.1:8080/v1" →
/// origin "http://127.0.0.1:8080", path "/v1/chat/completions".
struct LlmEndpoint {
  std::string origin;  ///< scheme://host[:port]
  std::string path;    ///< the chat-completions path
  bool operator==(const LlmEndpoint&) const = default;
};

/// The endpoint of a base URL (http:// or https://, optional port and path; a trailing
/// "/chat/completions" is kept, otherwise appended). Throws ConfigError naming the problem.
LlmEndpoint parseLlmEndpoint(std::string_view url);

/// The chat-completions client settings. An empty endpoint means no LLM is configured.
struct LlmConfig {
  /// Base URL of the OpenAI-compatible API, e.g. "http://127.0.0.1:8080/v1".
  std::string endpoint;
  /// Model name sent with each request; required when an endpoint is set.
  std::string model;
  /// Bearer token; empty = no Authorization header (typical for local servers).
  std::string api_key;
  /// Connect, send and receive timeout of each request.
  double timeout_seconds = 30.0;
  /// Further requests after a reply that holds no valid plan (the problem is sent back).
  int max_retries = 2;
  /// Sampling temperature; 0 for reproducible plans.
  double temperature = 0.0;
  /// Reply length limit sent as max_tokens; 0 = the server's default.
  int max_tokens = 0;
  /// Ask for a JSON reply with response_format {"type": "json_object"}.
  bool json_mode = true;

  template <class V>
  void fields(V& v) {
    v("endpoint", endpoint);
    v("model", model);
    v("api_key", api_key);
    v("timeout_seconds", timeout_seconds);
    v("max_retries", max_retries);
    v("temperature", temperature);
    v("max_tokens", max_tokens);
    v("json_mode", json_mode);
  }
  /// Throws ConfigError: malformed endpoint, endpoint without model, values out of range.
  void validate() const;

  /// True when an endpoint is set: the planner may ask the LLM.
  bool configured() const noexcept { return !endpoint.empty(); }
};

/// Looks up an environment variable; nullopt when unset.
using EnvLookup = std::function<std::optional<std::string>(const std::string& name)>;

/// The process environment (std::getenv).
std::optional<std::string> processEnvironment(const std::string& name);

/// `config` with the environment applied, per field: OG_LLM_ENDPOINT, OG_LLM_MODEL,
/// OG_LLM_API_KEY, OG_LLM_TIMEOUT, OG_LLM_MAX_RETRIES override it; OPENAI_BASE_URL and
/// OPENAI_API_KEY fill the endpoint / key only when still empty. Empty variables count as
/// unset. A non-numeric timeout or retry count throws InputError naming the variable.
/// Not validated.
LlmConfig applyLlmEnvironment(LlmConfig config, const EnvLookup& env = processEnvironment);

/// Defaults, then `file` (a JSON object of LlmConfig fields; skipped when empty), then the
/// environment (applyLlmEnvironment), validated. Problems throw InputError.
LlmConfig resolveLlmConfig(const std::filesystem::path& file = {},
                           const EnvLookup& env = processEnvironment);

/// The config as JSON with the API key masked ("sk-…" → "***"), for printing.
nlohmann::json redactedJson(const LlmConfig& config);

}  // namespace og
