#include "og/server/viewer_assets.hpp"

#include <fstream>
#include <sstream>
#include <string_view>

#include "og/core/embedded_file.hpp"
#include "og/core/error.hpp"

// OG_VIEWER_DIR (CMake): the build folder's copy of web/dist, empty files when the viewer was
// not built (cmake/CopyViewer.cmake). The assembler includes them byte for byte.
#ifndef OG_VIEWER_DIR
#error "OG_VIEWER_DIR must name the folder of the viewer files to compile in"
#endif

OG_EMBED_FILE(og_viewer_index_html, OG_VIEWER_DIR "/index.html");
OG_EMBED_FILE(og_viewer_viewer_js, OG_VIEWER_DIR "/viewer.js");

namespace og {

namespace fs = std::filesystem;

std::optional<ViewerFiles> embeddedViewer() {
  const auto index = og_embedded(og_viewer_index_html);
  const auto js = og_embedded(og_viewer_viewer_js);
  if (index.empty() || js.empty()) return std::nullopt;
  return ViewerFiles{std::string(index.begin(), index.end()), std::string(js.begin(), js.end()),
                     "the program"};
}

namespace {

std::string readViewerFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "viewer not built: run scripts/build-web (or give --static DIR)");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

ViewerFiles readViewerFiles(const fs::path& folder) {
  ViewerFiles files;
  files.index_html = readViewerFile(folder / "index.html");
  files.viewer_js = readViewerFile(folder / "viewer.js");
  files.origin = folder.string();
  return files;
}

}  // namespace og
