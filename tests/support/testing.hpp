#pragma once
// Helpers for every test executable.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace og::testing {

/// A fresh folder under the system temp dir, removed when destroyed.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const noexcept { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// Sets (or, with nullopt, unsets) an environment variable of this process and the programs it
/// starts; restores the previous value when destroyed. OpenMP reads OMP_NUM_THREADS once, at
/// start: in-process code takes omp_set_num_threads, programs the test starts take this.
class ScopedEnv {
 public:
  ScopedEnv(std::string name, const std::optional<std::string>& value);
  ~ScopedEnv();
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string name_;
  std::optional<std::string> previous_;
};

/// The shared data folder (../shared/data, or $OG_DATA_DIR).
std::filesystem::path dataDir();
/// True when dataDir()/relative exists; tests GTEST_SKIP() with a message otherwise.
bool haveData(const std::string& relative);
/// True when $OG_REQUIRE_SHARED_DATA is 1 (CI sets it): a test that needs the shared data
/// then fails instead of skipping, so that a broken data path cannot pass as a skip.
bool sharedDataRequired();

struct CliResult {
  int exit_code = -1;
  std::string out, err;
};
/// The octree-graph program the tests run.
std::filesystem::path cliPath();
/// Runs the octree-graph program with the arguments (no shell); captures stdout and stderr.
CliResult runCli(const std::vector<std::string>& args);

/// A folder in the build tree that outlives the test process, so the CTest entries of one
/// suite (one process each) share an expensive fixture. Made once, by `make` filling the folder
/// it is given, under an exclusive lock; remade when `key` (what the content depends on)
/// changes. The octree-graph program's modification time is part of the key.
std::filesystem::path sharedFixture(const std::string& name, const std::string& key,
                                    const std::function<void(const std::filesystem::path&)>& make);

/// True when `text` contains `part`.
inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// The message of the og::InputError that `f` throws; a test failure and "" when it throws none.
std::string inputErrorOf(const std::function<void()>& f);

/// Whole file as bytes / text.
std::string readFileBytes(const std::filesystem::path& file);
void writeFileBytes(const std::filesystem::path& file, const std::string& bytes);

}  // namespace og::testing

#define OG_REQUIRE_DATA(relative)                                                        \
  do {                                                                                   \
    if (!::og::testing::haveData(relative)) {                                            \
      if (::og::testing::sharedDataRequired())                                           \
        FAIL() << "shared data not found: " << (::og::testing::dataDir() / relative)      \
               << " (OG_REQUIRE_SHARED_DATA=1: it must be there)";                       \
      GTEST_SKIP() << "shared data not found: " << (::og::testing::dataDir() / relative); \
    }                                                                                    \
  } while (0)
