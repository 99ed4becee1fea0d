#include "testing.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "og/core/error.hpp"

namespace fs = std::filesystem;

namespace og::testing {

TempDir::TempDir() {
  std::random_device rd;
  for (int attempt = 0; attempt < 100; ++attempt) {
    fs::path p = fs::temp_directory_path() /
                 ("og-test-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    if (fs::create_directory(p)) {
      path_ = p;
      return;
    }
  }
  throw std::runtime_error("cannot create a temporary folder");
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

ScopedEnv::ScopedEnv(std::string name, const std::optional<std::string>& value)
    : name_(std::move(name)) {
  if (const char* v = std::getenv(name_.c_str())) previous_ = v;
  if (value)
    ::setenv(name_.c_str(), value->c_str(), 1);
  else
    ::unsetenv(name_.c_str());
}

ScopedEnv::~ScopedEnv() {
  if (previous_)
    ::setenv(name_.c_str(), previous_->c_str(), 1);
  else
    ::unsetenv(name_.c_str());
}

fs::path dataDir() {
  if (const char* env = std::getenv("OG_DATA_DIR")) return env;
  return OG_DATA_DIR;
}

bool haveData(const std::string& relative) { return fs::exists(dataDir() / relative); }

bool sharedDataRequired() {
  const char* v = std::getenv("OG_REQUIRE_SHARED_DATA");
  return v && std::string(v) == "1";
}

fs::path sharedFixture(const std::string& name, const std::string& key,
                       const std::function<void(const fs::path&)>& make) {
  const fs::path cli = OG_CLI_PATH;
  const fs::path base = cli.parent_path().parent_path().parent_path() / "test-fixtures";
  fs::create_directories(base);
  const std::string full_key =
      key + "\nprogram " +
      std::to_string(fs::last_write_time(cli).time_since_epoch().count());
  const fs::path folder = base / name, key_file = base / (name + ".key");
  const int lock = ::open((base / (name + ".lock")).c_str(), O_RDWR | O_CREAT, 0644);
  if (lock < 0 || ::flock(lock, LOCK_EX) != 0) throw std::runtime_error("cannot lock " + name);
  try {
    if (!fs::is_directory(folder) || readFileBytes(key_file) != full_key) {
      fs::remove_all(folder);
      fs::remove(key_file);
      const fs::path temp = base / (name + ".tmp-" + std::to_string(::getpid()));
      fs::remove_all(temp);
      fs::create_directories(temp);
      make(temp);
      fs::rename(temp, folder);
      writeFileBytes(key_file, full_key);
    }
  } catch (...) {
    ::close(lock);  // closing releases the lock
    throw;
  }
  ::close(lock);
  return folder;
}

std::string readFileBytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeFileBytes(const fs::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << bytes;
}

fs::path cliPath() { return OG_CLI_PATH; }

CliResult runCli(const std::vector<std::string>& args) {
  TempDir capture;
  const fs::path out_file = capture / "stdout", err_file = capture / "stderr";
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Hermetic: no LLM endpoint from the developer's environment.
    for (const char* v : {"OG_LLM_ENDPOINT", "OG_LLM_MODEL", "OG_LLM_API_KEY", "OPENAI_BASE_URL",
                          "OPENAI_API_KEY"})
      ::unsetenv(v);
    const int out = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, 1);
    ::dup2(err, 2);
    std::vector<char*> argv;
    std::string program = OG_CLI_PATH;
    argv.push_back(program.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  CliResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.out = readFileBytes(out_file);
  result.err = readFileBytes(err_file);
  return result;
}

std::string inputErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return "";
}

}  // namespace og::testing
