#pragma once
// Which viewer serve and export-html use: --static DIR, else $OG_WEB_DIR, else the one compiled
// into the program, else the web/dist folder of the source tree the program was built from.
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "og/server/viewer_assets.hpp"

namespace og::cli {

namespace fs = std::filesystem;

/// The web/dist folder of the source tree (a program built before scripts/build-web ran).
inline fs::path sourceWebDir() {
#ifdef OG_WEB_DIR
  return OG_WEB_DIR;
#else
  return "web/dist";
#endif
}

/// The viewer folder asked for: `option` (--static), else $OG_WEB_DIR; empty when neither.
inline fs::path requestedWebDir(const std::string& option) {
  if (!option.empty()) return option;
  if (const char* env = std::getenv("OG_WEB_DIR"); env && *env) return env;
  return {};
}

/// What --static's help says the default is.
inline std::string webDirDefaultText() {
  return "$OG_WEB_DIR, else the viewer compiled into the program" +
         std::string(hasEmbeddedViewer() ? "" : " (none in this build), else " + sourceWebDir().string());
}

}  // namespace og::cli
