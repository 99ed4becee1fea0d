#include "og/server/viewer_assets.hpp"

#include <fstream>
#include <sstream>
#include <string_view>

#include "og/core/error.hpp"

// OG_VIEWER_DIR (CMake): the build folder's copy of web/dist, empty files when the viewer was
// not built (cmake/CopyViewer.cmake). The assembler includes them byte for byte.
#ifndef OG_VIEWER_DIR
#error "OG_VIEWER_DIR must name the folder of the viewer files to compile in"
#endif

#define OG_INCBIN(name, file)                    \
  ".global " name "_begin\n"                     \
  ".hidden " name "_begin\n"                     \
  ".global " name "_end\n"                       \
  ".hidden " name "_end\n"                       \
  ".balign 16\n" name "_begin:\n"                \
  ".incbin \"" OG_VIEWER_DIR "/" file "\"\n" name \
  "_end:\n"                                      \
  ".byte 0\n"

__asm__(".pushsection .rodata\n" OG_INCBIN("og_viewer_index_html", "index.html")
            OG_INCBIN("og_viewer_viewer_js", "viewer.js") ".popsection\n");

extern "C" {
extern const char og_viewer_index_html_begin[], og_viewer_index_html_end[];
extern const char og_viewer_viewer_js_begin[], og_viewer_viewer_js_end[];
}

namespace og {

namespace fs = std::filesystem;

std::optional<ViewerFiles> embeddedViewer() {
  const std::string_view index(og_viewer_index_html_begin,
                               static_cast<std::size_t>(og_viewer_index_html_end - og_viewer_index_html_begin));
  const std::string_view js(og_viewer_viewer_js_begin,
                            static_cast<std::size_t>(og_viewer_viewer_js_end - og_viewer_viewer_js_begin));
  if (index.empty() || js.empty()) return std::nullopt;
  return ViewerFiles{std::string(index), std::string(js), "the program"};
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
