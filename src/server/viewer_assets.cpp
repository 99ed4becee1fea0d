#include "og/server/viewer_assets.hpp"


#include "og/core/embedded_file.hpp"
#include "og/core/error.hpp"
#include "og/io/file_bytes.hpp"

// OG_VIEWER_DIR (CMake): the build folder's copy of web/dist, empty files when the viewer was
// not built (cmake/CopyViewer.cmake). The assembler includes them byte for byte.
#ifndef OG_VIEWER_DIR
#error "OG_VIEWER_DIR must name the folder of the viewer files to compile in"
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

}  // namespace og
