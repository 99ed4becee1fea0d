#pragma once
// Reading a whole file into memory, with the errors every reader reports the same way.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "og/core/error.hpp"

namespace og {

/// The bytes of `file` (Byte: std::byte, unsigned char, std::uint8_t or char). Throws
/// InputError naming the file when it is missing, a folder, or cannot be read.
template <class Byte = std::byte>
std::vector<Byte> readFileBytes(const std::filesystem::path& file) {
  static_assert(sizeof(Byte) == 1, "readFileBytes reads bytes");
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw InputError(file, "is a folder, not a file");
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) {
    throw InputError(file, std::filesystem::exists(file, ec) ? "cannot open file" : "file not found");
  }
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(file, "cannot read file");
  std::vector<Byte> bytes(static_cast<std::size_t>(size));
  in.seekg(0);
  if (!bytes.empty() && !in.read(reinterpret_cast<char*>(bytes.data()), size))
    throw InputError(file, "cannot read file");
  return bytes;
}

/// The file as text (bytes unchanged); the same errors as readFileBytes.
inline std::string readTextFile(const std::filesystem::path& file) {
  const std::vector<char> bytes = readFileBytes<char>(file);
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace og
