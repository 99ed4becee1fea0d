#pragma once
// `octree-graph export-html`: the viewer page with the scene's data and script inlined, one file
// that opens from disk without a server (docs/server.md).
#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "og/server/scene_service.hpp"
#include "og/server/viewer_assets.hpp"

namespace og {

/// The line of index.html that export-html replaces by the inlined bundle.
inline constexpr std::string_view kViewerScriptTag = R"(<script src="viewer.js"></script>)";

/// {"graph": GET /api/graph with capabilities off, "leaves": {"<id>": boxes}, "cloud": base64 of
/// GET /api/cloud?max_points=max_points}.
nlohmann::json exportData(const SceneService& service, std::size_t max_points = kDefaultCloudPoints);

/// The viewer's index.html with the viewer.js tag replaced by
/// <script id="og-data" type="application/json">DATA</script><script>BUNDLE</script>. Throws
/// InputError when index.html lacks the tag.
std::string exportHtml(const SceneService& service, const ViewerFiles& viewer,
                       std::size_t max_points = kDefaultCloudPoints);
/// The same with the viewer read from `static_dir` (readViewerFiles: InputError "viewer not
/// built: run scripts/build-web" when index.html or viewer.js is missing).
std::string exportHtml(const SceneService& service, const std::filesystem::path& static_dir,
                       std::size_t max_points = kDefaultCloudPoints);
/// Writes exportHtml atomically.
void writeHtmlExport(const SceneService& service, const ViewerFiles& viewer,
                     const std::filesystem::path& out, std::size_t max_points = kDefaultCloudPoints);
void writeHtmlExport(const SceneService& service, const std::filesystem::path& static_dir,
                     const std::filesystem::path& out, std::size_t max_points = kDefaultCloudPoints);

/// What `octree-graph export-html` writes: the graph `file` (with its `cloud`, instances.ply, or
/// points sampled from the leaves) into the page `out`, with the viewer chooseViewer(static_dir)
/// picks.
struct HtmlExportRequest {
  std::filesystem::path file, out, cloud, static_dir;
  std::size_t max_points = kDefaultCloudPoints;
};
/// Writes the page; returns the line the command prints (nodes, edges, points, bytes, viewer).
std::string writeHtmlExport(const HtmlExportRequest& request);

/// Standard base64 (with padding) / its inverse (InputError on bad input).
std::string base64Encode(std::string_view bytes);
std::string base64Decode(std::string_view text);
/// JSON text made safe inside a <script> element: every "</" written "<\/", "<!--" as "<\u0021--".
std::string scriptSafeJson(const nlohmann::json& value);
/// The og-data JSON of an exported page (InputError when absent or malformed).
nlohmann::json extractExportData(std::string_view html);

}  // namespace og
