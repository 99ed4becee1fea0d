#include "og/query/llm_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>

#include "og/core/error.hpp"
#include "testing.hpp"

namespace og {
namespace {

// An environment made of a map.
EnvLookup envOf(std::map<std::string, std::string> vars) {
  return [vars = std::move(vars)](const std::string& name) -> std::optional<std::string> {
    auto it = vars.find(name);
    if (it == vars.end()) return std::nullopt;
    return it->second;
  };
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(LlmConfig, DefaultsAreValidAndUnconfigured) {
  const LlmConfig config;
  EXPECT_FALSE(config.configured());
  EXPECT_NO_THROW(config.validate());
  EXPECT_EQ(config.temperature, 0.0);
  EXPECT_EQ(config.max_retries, 2);
  EXPECT_EQ(config.timeout_seconds, 30.0);
  const LlmConfig resolved = resolveLlmConfig({}, envOf({}));
  EXPECT_FALSE(resolved.configured());
}

TEST(LlmConfig, ParsesEndpoints) {
  EXPECT_EQ(parseLlmEndpoint("http://127.0.0.1:8080/v1"),
            (LlmEndpoint{"http://127.0.0.1:8080", "/v1/chat/completions"}));
  EXPECT_EQ(parseLlmEndpoint("https://api.example.com/v1/"),
            (LlmEndpoint{"https://api.example.com", "/v1/chat/completions"}));
  EXPECT_EQ(parseLlmEndpoint("http://localhost:11434/v1/chat/completions"),
            (LlmEndpoint{"http://localhost:11434", "/v1/chat/completions"}));
  EXPECT_EQ(parseLlmEndpoint("http://gpu-box"),
            (LlmEndpoint{"http://gpu-box", "/chat/completions"}));
  EXPECT_EQ(parseLlmEndpoint("HTTP://Host:80/openai/v1"),
            (LlmEndpoint{"http://Host:80", "/openai/v1/chat/completions"}));
  EXPECT_EQ(parseLlmEndpoint("http://[::1]:8000/v1"),
            (LlmEndpoint{"http://[::1]:8000", "/v1/chat/completions"}));
}

TEST(LlmConfig, RejectsBadEndpoints) {
  EXPECT_NE(errorOf([] { parseLlmEndpoint("127.0.0.1:8080/v1"); }).find("must start with http://"),
            std::string::npos);
  EXPECT_NE(errorOf([] { parseLlmEndpoint("ftp://host/v1"); }).find("unsupported scheme 'ftp'"),
            std::string::npos);
  EXPECT_NE(errorOf([] { parseLlmEndpoint("http:///v1"); }).find("has no host"), std::string::npos);
  EXPECT_NE(errorOf([] { parseLlmEndpoint("http://h:99999/v1"); }).find("bad port '99999'"),
            std::string::npos);
  EXPECT_NE(errorOf([] { parseLlmEndpoint("http://h:/v1"); }).find("bad port ''"),
            std::string::npos);
  EXPECT_NE(errorOf([] { parseLlmEndpoint("http://h/v1?key=1"); }).find("no spaces, query"),
            std::string::npos);
  EXPECT_NE(errorOf([] { parseLlmEndpoint("http://user@h/v1"); }).find("user info"),
            std::string::npos);
}

TEST(LlmConfig, ValidateNamesTheProblem) {
  LlmConfig config;
  config.endpoint = "http://127.0.0.1:8080/v1";
  EXPECT_NE(errorOf([&] { config.validate(); }).find("model must be set"), std::string::npos);
  config.model = "qwen";
  EXPECT_NO_THROW(config.validate());
  EXPECT_TRUE(config.configured());
  auto bad = [&](auto change, const std::string& expected) {
    LlmConfig c = config;
    change(c);
    EXPECT_NE(errorOf([&] { c.validate(); }).find(expected), std::string::npos) << expected;
  };
  bad([](LlmConfig& c) { c.timeout_seconds = 0; }, "timeout_seconds");
  bad([](LlmConfig& c) { c.timeout_seconds = std::nan(""); }, "timeout_seconds");
  bad([](LlmConfig& c) { c.max_retries = -1; }, "max_retries");
  bad([](LlmConfig& c) { c.max_retries = 11; }, "max_retries");
  bad([](LlmConfig& c) { c.temperature = 2.5; }, "temperature");
  bad([](LlmConfig& c) { c.max_tokens = -3; }, "max_tokens");
  bad([](LlmConfig& c) { c.endpoint = "localhost:8080"; }, "must start with http://");
}

TEST(LlmConfig, LoadsFromAJsonFile) {
  testing::TempDir dir;
  const auto file = dir / "llm.json";
  testing::writeFileBytes(file, R"({"endpoint": "http://127.0.0.1:9000/v1", "model": "m1",
      "timeout_seconds": 5, "max_retries": 1, "max_tokens": 256, "json_mode": false})");
  const LlmConfig config = resolveLlmConfig(file, envOf({}));
  EXPECT_EQ(config.endpoint, "http://127.0.0.1:9000/v1");
  EXPECT_EQ(config.model, "m1");
  EXPECT_EQ(config.timeout_seconds, 5.0);
  EXPECT_EQ(config.max_retries, 1);
  EXPECT_EQ(config.max_tokens, 256);
  EXPECT_FALSE(config.json_mode);

  testing::writeFileBytes(file, R"({"endpoint": "http://h/v1", "model": "m", "modle": "x"})");
  const std::string unknown = errorOf([&] { resolveLlmConfig(file, envOf({})); });
  EXPECT_NE(unknown.find(file.string()), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("unknown key 'modle'"), std::string::npos) << unknown;

  testing::writeFileBytes(file, R"({"endpoint": "http://h/v1"})");
  const std::string no_model = errorOf([&] { resolveLlmConfig(file, envOf({})); });
  EXPECT_NE(no_model.find("model must be set"), std::string::npos) << no_model;
  EXPECT_THROW(resolveLlmConfig(dir / "missing.json", envOf({})), InputError);
}

TEST(LlmConfig, EnvironmentPrecedence) {
  testing::TempDir dir;
  const auto file = dir / "llm.json";
  testing::writeFileBytes(
      file, R"({"endpoint": "http://file-host/v1", "model": "file-model", "api_key": "file-key"})");
  // Nothing in the environment: the file.
  LlmConfig c = resolveLlmConfig(file, envOf({}));
  EXPECT_EQ(c.endpoint, "http://file-host/v1");
  EXPECT_EQ(c.api_key, "file-key");
  // OG_LLM_* override the file.
  c = resolveLlmConfig(file, envOf({{"OG_LLM_ENDPOINT", "http://og-host/v1"},
                                    {"OG_LLM_MODEL", "og-model"},
                                    {"OG_LLM_API_KEY", "og-key"},
                                    {"OG_LLM_TIMEOUT", "0.5"},
                                    {"OG_LLM_MAX_RETRIES", "4"}}));
  EXPECT_EQ(c.endpoint, "http://og-host/v1");
  EXPECT_EQ(c.model, "og-model");
  EXPECT_EQ(c.api_key, "og-key");
  EXPECT_EQ(c.timeout_seconds, 0.5);
  EXPECT_EQ(c.max_retries, 4);
  // OPENAI_* are fallbacks: they do not override the file ...
  c = resolveLlmConfig(file, envOf({{"OPENAI_BASE_URL", "http://openai-host/v1"},
                                    {"OPENAI_API_KEY", "openai-key"}}));
  EXPECT_EQ(c.endpoint, "http://file-host/v1");
  EXPECT_EQ(c.api_key, "file-key");
  // ... and fill what nothing else set.
  c = resolveLlmConfig({}, envOf({{"OPENAI_BASE_URL", "http://openai-host/v1"},
                                  {"OPENAI_API_KEY", "openai-key"},
                                  {"OG_LLM_MODEL", "m"}}));
  EXPECT_EQ(c.endpoint, "http://openai-host/v1");
  EXPECT_EQ(c.api_key, "openai-key");
  // OG_LLM_* beat OPENAI_*; empty variables count as unset.
  c = resolveLlmConfig({}, envOf({{"OG_LLM_ENDPOINT", "http://og-host/v1"},
                                  {"OPENAI_BASE_URL", "http://openai-host/v1"},
                                  {"OG_LLM_API_KEY", ""},
                                  {"OPENAI_API_KEY", "openai-key"},
                                  {"OG_LLM_MODEL", "m"}}));
  EXPECT_EQ(c.endpoint, "http://og-host/v1");
  EXPECT_EQ(c.api_key, "openai-key");
  // An API key alone configures nothing.
  c = resolveLlmConfig({}, envOf({{"OPENAI_API_KEY", "openai-key"}}));
  EXPECT_FALSE(c.configured());
}

TEST(LlmConfig, EnvironmentErrorsNameTheVariable) {
  const std::string timeout = errorOf([] {
    applyLlmEnvironment({}, envOf({{"OG_LLM_TIMEOUT", "soon"}}));
  });
  EXPECT_EQ(timeout,
            "environment variable OG_LLM_TIMEOUT: must be a number of seconds, got 'soon'");
  const std::string retries = errorOf([] {
    applyLlmEnvironment({}, envOf({{"OG_LLM_MAX_RETRIES", "2.5"}}));
  });
  EXPECT_EQ(retries, "environment variable OG_LLM_MAX_RETRIES: must be an integer, got '2.5'");
  const std::string no_model = errorOf([] {
    resolveLlmConfig({}, envOf({{"OG_LLM_ENDPOINT", "http://h/v1"}}));
  });
  EXPECT_NE(no_model.find("LLM configuration (environment)"), std::string::npos) << no_model;
  EXPECT_NE(no_model.find("model must be set"), std::string::npos) << no_model;
}

TEST(LlmConfig, ReadsTheProcessEnvironment) {
  ::setenv("OG_LLM_TEST_VARIABLE", "value-1", 1);
  EXPECT_EQ(processEnvironment("OG_LLM_TEST_VARIABLE"), "value-1");
  ::unsetenv("OG_LLM_TEST_VARIABLE");
  EXPECT_EQ(processEnvironment("OG_LLM_TEST_VARIABLE"), std::nullopt);
}

TEST(LlmConfig, RedactedJsonMasksTheKey) {
  LlmConfig config;
  config.endpoint = "http://h/v1";
  config.model = "m";
  config.api_key = "sk-secret";
  const auto json = redactedJson(config);
  EXPECT_EQ(json["api_key"], "***");
  EXPECT_EQ(json["model"], "m");
  EXPECT_EQ(json.dump().find("sk-secret"), std::string::npos);
  config.api_key.clear();
  EXPECT_EQ(redactedJson(config)["api_key"], "");
}

}  // namespace
}  // namespace og
