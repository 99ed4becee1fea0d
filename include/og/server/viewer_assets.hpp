#pragma once
// The browser viewer's two files (web/dist: index.html, viewer.js), from a folder or compiled
// into the program, so that serve and export-html work from any directory and after
// installation (docs/viewer.md).
#include <filesystem>
#include <optional>
#include <string>

namespace og {

/// The built viewer.
struct ViewerFiles {
  std::string index_html;
  std::string viewer_js;
  std::string origin;  ///< where they came from, for messages: a folder, or "the program"
};

/// The viewer compiled into the program: web/dist as scripts/build-web left it when the program
/// was built; nullopt when it was built without the viewer.
std::optional<ViewerFiles> embeddedViewer();
/// Whether the program carries a viewer (without copying it).
bool hasEmbeddedViewer();

/// index.html and viewer.js of `folder`. Throws InputError "viewer not built: run
/// scripts/build-web" naming the missing file.
ViewerFiles readViewerFiles(const std::filesystem::path& folder);

/// Where `serve` and `export-html` take the viewer from, in this order: the folder `static_dir`
/// names (--static), the folder $OG_WEB_DIR, the viewer compiled into the program, the web/dist
/// folder of the source tree the program was built from. Either `embedded` or `folder` is set.
struct ViewerSource {
  std::optional<ViewerFiles> embedded;
  std::filesystem::path folder;
};
ViewerSource chooseViewer(const std::string& static_dir);
/// What --static's help says the default is.
std::string viewerDefaultText();

}  // namespace og
