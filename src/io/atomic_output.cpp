#include "og/io/atomic_output.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <random>
#include <cstring>
#include <string>

#include "og/core/error.hpp"

namespace fs = std::filesystem;

namespace og {

namespace {
fs::path tempSibling(const fs::path& target) {
  std::random_device rd;
  return fs::path(target.string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                  std::to_string(rd() % 100000));
}

/// Removes temporaries of `target` ("<target>.tmp-<pid>-<n>") whose process is gone: what a
/// killed writer leaves behind.
void removeStaleSiblings(const fs::path& target) {
  std::error_code ec;
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = target.filename().string() + ".tmp-";
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!name.starts_with(prefix)) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid > 0 && pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)
      fs::remove_all(e.path(), ec);
  }
}
}  // namespace

void removeStaleTemporaries(const fs::path& target) { removeStaleSiblings(target); }

bool isTemporaryOutput(const fs::path& path) {
  return path.filename().string().find(".tmp-") != std::string::npos;
}

void checkOutputFiles(const std::vector<fs::path>& files) {
  for (std::size_t i = 0; i < files.size(); ++i) {
    const fs::path& out = files[i];
    if (out.empty()) continue;
    const fs::path parent = out.parent_path();
    if (!parent.empty() && !fs::is_directory(parent)) throw InputError(out.string(), "output folder does not exist");
    if (fs::is_directory(out)) throw InputError(out.string(), "is a folder");
    for (std::size_t j = 0; j < files.size(); ++j)
      if (j != i && files[j] == out) throw InputError(out.string(), "named for two outputs");
  }
}

void writeFileAtomic(const fs::path& file, const std::function<void(std::ostream&)>& write) {
  if (file.has_parent_path() && !fs::is_directory(file.parent_path()))
    throw InputError(file, "output folder does not exist");
  removeStaleSiblings(file);
  const fs::path temp = tempSibling(file);
  try {
    {
      std::ofstream out(temp, std::ios::binary | std::ios::trunc);
      if (!out) throw InputError(file, "cannot create file");
      errno = 0;
      write(out);
      out.close();  // close() flushes; a failure here (disk full) must not go unnoticed
      if (!out)
        throw InputError(file, errno != 0 ? std::string("write failed: ") + std::strerror(errno)
                                          : std::string("write failed (disk full?)"));
    }
    std::error_code ec;
    fs::rename(temp, file, ec);
    if (ec) throw InputError(file, "cannot move output into place: " + ec.message());
  } catch (...) {
    std::error_code ec;
    fs::remove(temp, ec);
    throw;
  }
}

AtomicDirectory::AtomicDirectory(fs::path target) : target_(std::move(target)) {
  if (target_.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(target_.parent_path(), ec);
    if (ec) throw InputError(target_, "cannot create parent folder: " + ec.message());
  }
  removeStaleSiblings(target_);
  temp_ = tempSibling(target_);
  std::error_code ec;
  fs::create_directories(temp_, ec);
  if (ec) throw InputError(target_, "cannot create output folder: " + ec.message());
}

AtomicDirectory::~AtomicDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_, ec);
  }
}

void AtomicDirectory::commit() {
  std::error_code ec;
  if (fs::exists(target_)) {
    // Swap the new folder and the old in one step, so that the target is always one complete
    // output, then remove the old one (now under the temporary name).
    if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
      committed_ = true;
      fs::remove_all(temp_, ec);
      return;
    }
    if (errno != EINVAL && errno != ENOSYS)  // else: a filesystem without exchange
      throw InputError(target_, std::string("cannot replace existing output: ") + std::strerror(errno));
    fs::remove_all(target_, ec);
    if (ec) throw InputError(target_, "cannot replace existing output: " + ec.message());
  }
  fs::rename(temp_, target_, ec);
  if (ec) throw InputError(target_, "cannot move output into place: " + ec.message());
  committed_ = true;
}

}  // namespace og
