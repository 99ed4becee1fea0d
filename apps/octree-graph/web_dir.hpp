#pragma once
// Where serve and export-html find the built viewer.
#include <cstdlib>
#include <filesystem>

namespace og::cli {

namespace fs = std::filesystem;

/// $OG_WEB_DIR, else the web/dist folder of the source tree the program was built from.
inline fs::path defaultWebDir() {
  if (const char* env = std::getenv("OG_WEB_DIR"); env && *env) return env;
#ifdef OG_WEB_DIR
  return OG_WEB_DIR;
#else
  return "web/dist";
#endif
}

}  // namespace og::cli
