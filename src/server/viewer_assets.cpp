#include "og/server/viewer_assets.hpp"

#include <cstdlib>

#include "og/core/embedded_file.hpp"
#include "og/core/error.hpp"
#include "og/io/file_bytes.hpp"

// OG_VIEWER_DIR (CMake): the build folder's copy of web/dist, empty files when the viewer was
// not built (cmake/CopyViewer.cmake). The assembler includes them byte for byte.
#ifndef OG_VIEWER_DIR
#error "OG_VIEWER_DIR must name the folder of the viewer files to compile in"
#endif

// OG_SOURCE_WEB_DIR (CMake): the source tree's web/dist, for a program built before the viewer.
#ifndef OG_SOURCE_WEB_DIR
#define OG_SOURCE_WEB_DIR "web/dist"
#endif

OG_EMBED_FILE(og_viewer_index_html, OG_VIEWER_DIR "/index.html");
OG_EMBED_FILE(og_viewer_viewer_js, OG_VIEWER_DIR "/viewer.js");

namespace og {

namespace fs = std::filesystem;

bool hasEmbeddedViewer() {
  return !og_embedded(og_viewer_index_html).empty() && !og_embedded(og_viewer_viewer_js).empty();
}

std::optional<ViewerFiles> embeddedViewer() {
  if (!hasEmbeddedViewer()) return std::nullopt;
  const auto index = og_embedded(og_viewer_index_html);
  const auto js = og_embedded(og_viewer_viewer_js);
  return ViewerFiles{std::string(index.begin(), index.end()), std::string(js.begin(), js.end()),
                     "the program"};
}

namespace {

std::string readViewerFile(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    throw InputError(file, "viewer not built: run scripts/build-web (or give --static DIR)");
  return readTextFile(file);
}

}  // namespace

ViewerFiles readViewerFiles(const fs::path& folder) {
  ViewerFiles files;
  files.index_html = readViewerFile(folder / "index.html");
  files.viewer_js = readViewerFile(folder / "viewer.js");
  files.origin = folder.string();
  return files;
}

ViewerSource chooseViewer(const std::string& static_dir) {
  if (!static_dir.empty()) return {std::nullopt, static_dir};
  if (const char* env = std::getenv("OG_WEB_DIR"); env && *env) return {std::nullopt, env};
  if (auto viewer = embeddedViewer()) return {std::move(viewer), {}};
  return {std::nullopt, OG_SOURCE_WEB_DIR};
}

std::string viewerDefaultText() {
  return "$OG_WEB_DIR, else the viewer compiled into the program" +
         std::string(hasEmbeddedViewer() ? "" : " (none in this build), else " OG_SOURCE_WEB_DIR);
}

}  // namespace og
