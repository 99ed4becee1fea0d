#pragma once
// Outputs that appear whole or not at all: write to a temporary name, rename on success.
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <vector>

namespace og {

/// Writes `file` through `write` into "<file>.tmp-<pid>-<n>" and renames it into place when
/// write returns; on an exception the temporary is removed and the exception propagates.
/// Temporaries of `file` left by writers that were killed are removed first.
void writeFileAtomic(const std::filesystem::path& file,
                     const std::function<void(std::ostream&)>& write);

/// Checks a command's output files before any is written, so a bad one leaves no output at all:
/// each (empty paths skipped) must lie in an existing folder, not be a folder, and be named once.
/// InputError naming the file otherwise.
void checkOutputFiles(const std::vector<std::filesystem::path>& files);

/// A folder built under a temporary name beside `target` and moved into place by commit().
/// Destroyed uncommitted, it removes the temporary folder. An existing target is replaced in
/// one atomic exchange (Linux renameat2), so `target` is at every moment either the previous
/// complete output or the new one. Temporaries of `target` left by killed writers are removed
/// when the next one starts.
class AtomicDirectory {
 public:
  explicit AtomicDirectory(std::filesystem::path target);
  ~AtomicDirectory();
  AtomicDirectory(const AtomicDirectory&) = delete;
  AtomicDirectory& operator=(const AtomicDirectory&) = delete;

  /// Where to write now (the temporary folder).
  const std::filesystem::path& path() const noexcept { return temp_; }
  const std::filesystem::path& target() const noexcept { return target_; }
  void commit();

 private:
  std::filesystem::path target_, temp_;
  bool committed_ = false;
};

/// Removes "<target>.tmp-<pid>-<n>" files and folders whose writing process is gone.
void removeStaleTemporaries(const std::filesystem::path& target);
/// True for the name of a temporary output ("….tmp-<pid>-<n>").
bool isTemporaryOutput(const std::filesystem::path& path);

}  // namespace og
