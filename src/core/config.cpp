#include "og/core/config.hpp"

#include <fstream>

namespace og {

nlohmann::json loadJsonFile(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "cannot open file");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // syntax errors, numbers out of range (1e999)
    throw InputError(file, std::string("invalid JSON: ") + e.what());
  }
}

}  // namespace og
