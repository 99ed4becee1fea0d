#pragma once
// Shared helpers of the fuzz targets: a per-process scratch folder (readers that take a path
// read the fuzzed bytes from a file in it) and the rule every target follows: bad input throws
// og::InputError (caught: the expected outcome); any other exception escapes and libFuzzer
// reports it as a crash.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <string_view>
#include <system_error>

#include "og/core/config.hpp"
#include "og/core/error.hpp"

namespace og::fuzz {

/// $OG_FUZZ_TMP, else /dev/shm (in memory), else the system temp folder; one folder per process,
/// removed at exit.
inline const std::filesystem::path& scratchDir() {
  static const std::filesystem::path dir = [] {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path base;
    if (const char* env = std::getenv("OG_FUZZ_TMP"); env && *env) {
      base = env;
    } else if (fs::is_directory("/dev/shm", ec)) {
      base = "/dev/shm";
    } else {
      base = fs::temp_directory_path();
    }
    fs::path d = base / ("og-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::atexit([] {
      std::error_code e;
      std::filesystem::remove_all(scratchDir(), e);
    });
    return d;
  }();
  return dir;
}

/// Writes `size` bytes to `file` (creating its folder), replacing what was there.
inline void writeFile(const std::filesystem::path& file, const std::uint8_t* data, std::size_t size) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) std::abort();  // the scratch folder is broken: not the reader's fault
}
inline void writeFile(const std::filesystem::path& file, std::string_view text) {
  writeFile(file, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

/// The fuzzed bytes in scratchDir()/name.
inline std::filesystem::path inputFile(const std::string& name, const std::uint8_t* data,
                                       std::size_t size) {
  const std::filesystem::path file = scratchDir() / name;
  writeFile(file, data, size);
  return file;
}

/// Runs f(); an InputError (or ConfigError) is the expected outcome of bad input.
template <class F>
int expectInputError(F&& f) {
  try {
    f();
  } catch (const og::InputError&) {
  } catch (const og::ConfigError&) {
  }
  return 0;
}

/// Keeps a value from being optimised away.
template <class T>
inline void use(const T& value) {
  asm volatile("" : : "r"(&value) : "memory");
}

}  // namespace og::fuzz
