#include "og/query/llm_config.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>

#include "og/core/error.hpp"

namespace og {
namespace {

std::string lower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// A number from an environment variable; InputError naming the variable otherwise.
template <class T>
T envNumber(const std::string& name, const std::string& value, const char* what) {
  T out{};
  const char* begin = value.data();
  const char* end = begin + value.size();
  const auto [ptr, ec] = std::from_chars(begin, end, out);
  if (ec != std::errc() || ptr != end) {
    throw InputError("environment variable " + name + ": must be " + what + ", got '" + value +
                     "'");
  }
  return out;
}

}  // namespace

LlmEndpoint parseLlmEndpoint(std::string_view url) {
  const auto scheme_end = url.find("://");
  if (scheme_end == std::string_view::npos)
    throw ConfigError("endpoint '" + std::string(url) + "' must start with http:// or https://");
  const std::string scheme = lower(url.substr(0, scheme_end));
  if (scheme != "http" && scheme != "https") {
    throw ConfigError("endpoint '" + std::string(url) + "': unsupported scheme '" + scheme +
                      "' (use http:// or https://)");
  }
  const std::string_view rest = url.substr(scheme_end + 3);
  for (char c : rest) {
    if (std::isspace(static_cast<unsigned char>(c)) || c == '?' || c == '#' || c == '@') {
      throw ConfigError("endpoint '" + std::string(url) +
                        "': no spaces, query, fragment or user info allowed");
    }
  }
  const auto slash = rest.find('/');
  const std::string_view authority = rest.substr(0, slash);
  std::string path = slash == std::string_view::npos ? "" : std::string(rest.substr(slash));

  std::string_view host = authority;
  std::string_view port;
  bool has_port = false;
  if (!authority.empty() && authority.front() == '[') {  // [IPv6]:port
    const auto close = authority.find(']');
    if (close == std::string_view::npos)
      throw ConfigError("endpoint '" + std::string(url) + "': unclosed '[' in the host");
    host = authority.substr(0, close + 1);
    const std::string_view after = authority.substr(close + 1);
    if (!after.empty()) {
      if (after.front() != ':')
        throw ConfigError("endpoint '" + std::string(url) + "': bad text after the host");
      port = after.substr(1);
      has_port = true;
    }
  } else if (const auto colon = authority.find(':'); colon != std::string_view::npos) {
    host = authority.substr(0, colon);
    port = authority.substr(colon + 1);
    has_port = true;
  }
  if (host.empty() || host == "[]")
    throw ConfigError("endpoint '" + std::string(url) + "' has no host");
  if (has_port) {
    int value = 0;
    const auto [ptr, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (ec != std::errc() || ptr != port.data() + port.size() || value < 1 || value > 65535)
      throw ConfigError("endpoint '" + std::string(url) + "': bad port '" + std::string(port) +
                        "'");
  }
  while (!path.empty() && path.back() == '/') path.pop_back();
  if (!path.ends_with("/chat/completions")) path += "/chat/completions";
  std::string origin = scheme + "://" + std::string(host);
  if (!port.empty()) origin += ":" + std::string(port);
  return {origin, path};
}

void LlmConfig::validate() const {
  if (!endpoint.empty()) {
    parseLlmEndpoint(endpoint);
    configCheck(!model.empty(), "model must be set when an endpoint is (e.g. OG_LLM_MODEL)");
  }
  configCheck(std::isfinite(timeout_seconds) && timeout_seconds > 0 && timeout_seconds <= 3600,
              "timeout_seconds must be > 0 and at most 3600");
  configCheck(max_retries >= 0 && max_retries <= 10, "max_retries must be between 0 and 10");
  configCheck(std::isfinite(temperature) && temperature >= 0 && temperature <= 2,
              "temperature must be between 0 and 2");
  configCheck(max_tokens >= 0, "max_tokens must be >= 0 (0 = the server's default)");
}

std::optional<std::string> processEnvironment(const std::string& name) {
  const char* value = std::getenv(name.c_str());
  if (!value) return std::nullopt;
  return std::string(value);
}

LlmConfig applyLlmEnvironment(LlmConfig config, const EnvLookup& env) {
  auto get = [&](const char* name) -> std::optional<std::string> {
    auto value = env(name);
    if (value && value->empty()) return std::nullopt;
    return value;
  };
  if (auto v = get("OG_LLM_ENDPOINT")) config.endpoint = *v;
  if (auto v = get("OG_LLM_MODEL")) config.model = *v;
  if (auto v = get("OG_LLM_API_KEY")) config.api_key = *v;
  if (auto v = get("OG_LLM_TIMEOUT"))
    config.timeout_seconds = envNumber<double>("OG_LLM_TIMEOUT", *v, "a number of seconds");
  if (auto v = get("OG_LLM_MAX_RETRIES"))
    config.max_retries = envNumber<int>("OG_LLM_MAX_RETRIES", *v, "an integer");
  if (config.endpoint.empty()) {
    if (auto v = get("OPENAI_BASE_URL")) config.endpoint = *v;
  }
  if (config.api_key.empty()) {
    if (auto v = get("OPENAI_API_KEY")) config.api_key = *v;
  }
  return config;
}

LlmConfig resolveLlmConfig(const std::filesystem::path& file, const EnvLookup& env) {
  LlmConfig config;
  if (!file.empty()) config = loadConfig<LlmConfig>(loadJsonFile(file), file.string());
  config = applyLlmEnvironment(std::move(config), env);
  try {
    config.validate();
  } catch (const ConfigError& e) {
    const std::string where = file.empty() ? std::string("LLM configuration (environment)")
                                           : file.string() + " with the environment";
    throw InputError(where, e.what());
  }
  return config;
}

nlohmann::json redactedJson(const LlmConfig& config) {
  nlohmann::json json = toJson(config);
  if (!config.api_key.empty()) json["api_key"] = "***";
  return json;
}

}  // namespace og
