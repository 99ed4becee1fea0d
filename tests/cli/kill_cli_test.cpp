// Sudden death: build, perceive, synth and export killed with SIGKILL at 28 random moments
// each (at least 20 of them while the command runs). Their output must at every moment be one complete output (the previous one or the new
// one), never partial; a rerun succeeds and leaves no temporary behind. Failed writes (a
// file-size limit, a full filesystem) exit 2 with a clear error and leave nothing.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <thread>

#include "testing.hpp"

extern char** environ;

namespace og {
namespace {

namespace fs = std::filesystem;
using testing::contains;
using testing::runCli;
using Clock = std::chrono::steady_clock;

/// Killed runs per test: enough for 20 kills that land while the command runs.
constexpr int kMaxKillRuns = 56;

/// A random moment in [0, 0.9 × `run`): when to kill a command whose complete run took `run`
/// (each command by its own time, so a shorter one is not killed only after it finished).
std::chrono::microseconds killMoment(std::mt19937& rng, Clock::duration run) {
  const double us = static_cast<double>(std::chrono::duration_cast<std::chrono::microseconds>(run).count());
  return std::chrono::microseconds(static_cast<long>(std::uniform_real_distribution<double>(0.0, 0.9)(rng) * us));
}

/// Every file under `dir` by relative path → its bytes' hash (report.json: present only, it
/// holds timings). Empty when `dir` does not exist.
std::map<std::string, std::size_t> fingerprint(const fs::path& dir) {
  std::map<std::string, std::size_t> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dir).string();
    out[rel] = e.path().filename() == "report.json" ? 0 : std::hash<std::string>{}(testing::readFileBytes(e.path()));
  }
  return out;
}

std::vector<fs::path> temporariesBeside(const fs::path& dir) {
  std::vector<fs::path> found;
  for (const auto& e : fs::directory_iterator(dir))
    if (contains(e.path().filename().string(), ".tmp-")) found.push_back(e.path());
  return found;
}

/// Starts the program with `args` (output discarded), kills it with SIGKILL after `delay`, and
/// waits for it. Returns true when it had already finished.
bool runAndKill(const std::vector<std::string>& args, std::chrono::microseconds delay) {
  const std::string program = testing::cliPath().string();
  std::vector<std::string> argv_strings{program};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_strings) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("posix_spawn failed");
  std::this_thread::sleep_for(delay);
  const bool finished = ::waitpid(pid, nullptr, WNOHANG) == pid;
  if (!finished) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
  }
  return finished;
}

class KillCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string config = R"({"cloud_spacing": 0.05, "write_mesh": false, "max_frames": 24})";
    scan_ = new fs::path(testing::sharedFixture("kill_scan", config, [&](const fs::path& folder) {
      testing::writeFileBytes(folder / "synth.json", config);
      const auto r = runCli({"synth", "--preset", "small", "--seed", "1", "--config", (folder / "synth.json").string(),
                             "--data", testing::dataDir().string(), "--out", (folder / "scan").string(), "-q"});
      if (r.exit_code != 0) throw std::runtime_error("synth failed: " + r.err);
      const auto b = runCli({"build", (folder / "scan").string(), "--data", testing::dataDir().string(),
                             "--stride", "2", "--out", (folder / "built").string(), "-q"});
      if (b.exit_code != 0) throw std::runtime_error("build failed: " + b.err);
    }));
  }
  static void TearDownTestSuite() {
    delete scan_;
    scan_ = nullptr;
  }
  static fs::path scan() { return *scan_ / "scan"; }
  static fs::path built() { return *scan_ / "built"; }

  /// Runs `a` once to completion into `out`, then alternately `b` and `a` killed at a random
  /// moment in [0, 0.9 × that command's complete run] until 20 kills landed before the command
  /// finished (at most kMaxKillRuns runs, so a loaded machine does not make a run finish first
  /// too often): after each run `out` must equal the complete output of a or of b. Finally a
  /// complete rerun must succeed and leave no temporary.
  void killRepeatedly(const fs::path& out, const std::vector<std::string>& a, const std::vector<std::string>& b) {
    const auto t0 = Clock::now();
    ASSERT_EQ(runCli(b).exit_code, 0);
    const auto t1 = Clock::now();
    const auto print_b = fingerprint(out);
    ASSERT_EQ(runCli(a).exit_code, 0);
    const auto full_b = t1 - t0, full_a = Clock::now() - t1;
    const auto print_a = fingerprint(out);
    ASSERT_FALSE(print_a.empty());
    ASSERT_NE(print_a, print_b) << "the two runs must write different outputs";
    std::mt19937 rng(20261223);
    int killed = 0;
    bool is_a = true;
    for (int i = 0; i < kMaxKillRuns && killed < 20; ++i) {
      const auto delay = killMoment(rng, is_a ? full_b : full_a);
      killed += !runAndKill(is_a ? b : a, delay);
      const auto now = fingerprint(out);
      ASSERT_TRUE(now == print_a || now == print_b)
          << "kill " << i << " after " << delay.count() << " us left a partial output (" << now.size() << " files)";
      is_a = now == print_a;
    }
    EXPECT_GE(killed, 20) << "most kills must land while the command runs";
    ASSERT_EQ(runCli(a).exit_code, 0);
    EXPECT_EQ(fingerprint(out), print_a);
    EXPECT_TRUE(temporariesBeside(out.parent_path()).empty()) << temporariesBeside(out.parent_path()).front();
  }
  testing::TempDir t_;

 private:
  static fs::path* scan_;
};
fs::path* KillCli::scan_ = nullptr;

TEST_F(KillCli, BuildIsAlwaysOneCompleteOutput) {
  const std::string out = (t_ / "out").string(), data = testing::dataDir().string();
  killRepeatedly(t_ / "out", {"build", scan().string(), "--data", data, "--stride", "2", "--out", out, "-q"},
                 {"build", scan().string(), "--data", data, "--stride", "3", "--out", out, "-q"});
}

TEST_F(KillCli, PerceiveIsAlwaysOneCompleteOutput) {
  const std::string out = (t_ / "out").string();
  killRepeatedly(t_ / "out", {"perceive", scan().string(), "--stride", "8", "--out", out, "-q"},
                 {"perceive", scan().string(), "--stride", "12", "--out", out, "-q"});
}

TEST_F(KillCli, SynthIsAlwaysOneCompleteOutput) {
  const fs::path config = t_ / "synth.json";
  testing::writeFileBytes(config, R"({"cloud_spacing": 0.05, "write_mesh": false, "max_frames": 4})");
  const std::vector<std::string> common{"synth", "--preset", "small", "--config", config.string(), "--data",
                                        testing::dataDir().string(), "--out", (t_ / "out").string(), "-q"};
  std::vector<std::string> a = common, b = common;
  a.insert(a.end(), {"--seed", "4"});
  b.insert(b.end(), {"--seed", "5"});
  killRepeatedly(t_ / "out", a, b);
}

TEST_F(KillCli, ExportFilesAreAlwaysOneCompleteFile) {
  const fs::path dir = t_ / "out";
  fs::create_directories(dir);
  const std::string ogx = (built() / "scene.ogx").string();
  // Each file is written atomically on its own: every file must be a or b, never cut short.
  const auto files = [&] { return fingerprint(dir); };
  const std::vector<std::string> a{"export", ogx, "--glb", (dir / "s.glb").string(), "--json", (dir / "s.json").string(), "-q"};
  std::vector<std::string> b = a;
  b.insert(b.end(), {"--leaves", "--features", "--ply", (dir / "s.ply").string()});
  const auto t0 = Clock::now();
  ASSERT_EQ(runCli(b).exit_code, 0);
  const auto t1 = Clock::now();
  const auto print_b = files();
  ASSERT_EQ(runCli(a).exit_code, 0);
  const auto full_b = t1 - t0, full_a = Clock::now() - t1;
  const auto print_a = files();
  std::mt19937 rng(7);
  int killed = 0;
  for (int i = 0; i < kMaxKillRuns && killed < 20; ++i) {
    killed += !runAndKill(i % 2 ? a : b, killMoment(rng, i % 2 ? full_a : full_b));
    for (const auto& [name, hash] : files()) {
      if (contains(name, ".tmp-")) continue;  // a killed writer's temporary: removed by the next
      const bool is_a = print_a.count(name) && print_a.at(name) == hash;
      const bool is_b = print_b.count(name) && print_b.at(name) == hash;
      EXPECT_TRUE(is_a || is_b) << "kill " << i << ": " << name << " is partial";
    }
  }
  EXPECT_GE(killed, 20);
  ASSERT_EQ(runCli(b).exit_code, 0);
  for (const auto& [name, hash] : files()) EXPECT_FALSE(contains(name, ".tmp-")) << name;
  EXPECT_EQ(files(), print_b);
}

TEST_F(KillCli, AFileSizeLimitGivesExitTwoAndLeavesNothing) {
  const fs::path out = t_ / "limited";
  // The limit applies to the child only: set it in a shell that then runs the program.
  const std::string cmd = "ulimit -f 100 && exec '" + testing::cliPath().string() + "' build '" + scan().string() +
                          "' --data '" + testing::dataDir().string() + "' --stride 2 --out '" + out.string() +
                          "' -q 2>'" + (t_ / "err.txt").string() + "'";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string err = testing::readFileBytes(t_ / "err.txt");
  EXPECT_TRUE(contains(err, "error: ")) << err;
  EXPECT_TRUE(contains(err, "write failed: File too large")) << err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(temporariesBeside(t_.path()).empty());
}

TEST_F(KillCli, AFullFilesystemGivesExitTwoAndLeavesNothing) {
  const fs::path mnt = t_ / "small";
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=256k") != 0)
    GTEST_SKIP() << "cannot mount a small tmpfs here (needs root): " << std::strerror(errno);
  const auto r = runCli({"build", scan().string(), "--data", testing::dataDir().string(), "--stride", "2", "--out",
                         (mnt / "out").string(), "-q"});
  const bool left = fs::exists(mnt / "out") || !temporariesBeside(mnt).empty();
  ::umount(mnt.c_str());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "No space left on device")) << r.err;
  EXPECT_FALSE(left);
}

}  // namespace
}  // namespace og
