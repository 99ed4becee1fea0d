#include "og/io/class_names.hpp"

#include <fstream>

#include "og/core/error.hpp"

namespace og {

std::vector<std::string> readClassNames(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "cannot open the vocabulary file");
  std::vector<std::string> names;
  std::string line;
  while (std::getline(in, line)) {
    const auto begin = line.find_first_not_of(" \t\r");
    if (begin == std::string::npos || line[begin] == '#') continue;
    const auto end = line.find_last_not_of(" \t\r");
    names.push_back(line.substr(begin, end + 1 - begin));
  }
  if (in.bad()) throw InputError(file, "read error");
  if (names.empty()) throw InputError(file, "the vocabulary file lists no class names");
  return names;
}

}  // namespace og
