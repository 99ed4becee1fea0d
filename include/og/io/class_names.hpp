#pragma once
// A vocabulary file: one class name per line.
#include <filesystem>
#include <string>
#include <vector>

namespace og {

/// The class names of a text file, one per line, trimmed; blank lines and lines starting with
/// '#' are skipped. Throws InputError naming the file when it cannot be read or lists no name.
std::vector<std::string> readClassNames(const std::filesystem::path& file);

}  // namespace og
