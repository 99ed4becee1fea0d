#include "og/server/export_html.hpp"

#include <fmt/format.h>

#include <algorithm>


#include "og/core/error.hpp"
#include "og/io/atomic_output.hpp"

namespace og {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
constexpr std::string_view kDataOpen = R"(<script id="og-data" type="application/json">)";

void replaceAll(std::string& text, std::string_view from, std::string_view to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
}

/// A script body that cannot end its <script> element early: "</script" → "<\/script" (the same
/// text inside JS strings, regexes and comments).
std::string scriptSafeCode(std::string code) {
  for (std::size_t at = 0; (at = code.find("</", at)) != std::string::npos; at += 3) {
    std::string next = code.substr(at + 2, 6);
    for (char& c : next) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (next == "script") code.replace(at, 2, "<\\/");
  }
  return code;
}

}  // namespace

std::string base64Encode(std::string_view bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const auto a = static_cast<unsigned char>(bytes[i]), b = static_cast<unsigned char>(bytes[i + 1]),
               c = static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[a >> 2];
    out += kAlphabet[((a & 3) << 4) | (b >> 4)];
    out += kAlphabet[((b & 15) << 2) | (c >> 6)];
    out += kAlphabet[c & 63];
  }
  if (i + 1 == bytes.size()) {
    const auto a = static_cast<unsigned char>(bytes[i]);
    out += kAlphabet[a >> 2];
    out += kAlphabet[(a & 3) << 4];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const auto a = static_cast<unsigned char>(bytes[i]), b = static_cast<unsigned char>(bytes[i + 1]);
    out += kAlphabet[a >> 2];
    out += kAlphabet[((a & 3) << 4) | (b >> 4)];
    out += kAlphabet[(b & 15) << 2];
    out += '=';
  }
  return out;
}

std::string base64Decode(std::string_view text) {
  if (text.size() % 4 != 0) throw InputError("base64: length is not a multiple of 4");
  auto value = [](char c) -> int {
    const char* p = std::char_traits<char>::find(kAlphabet, 64, c);
    if (!p) throw InputError(fmt::format("base64: bad character '{}'", c));
    return static_cast<int>(p - kAlphabet);
  };
  std::string out;
  out.reserve(text.size() / 4 * 3);
  for (std::size_t i = 0; i < text.size(); i += 4) {
    const bool last = i + 4 == text.size();
    const int pad = last ? int(text[i + 3] == '=') + int(text[i + 2] == '=') : 0;
    if (pad == 1 && text[i + 2] == '=') throw InputError("base64: bad padding");
    const int a = value(text[i]), b = value(text[i + 1]);
    const int c = pad >= 2 ? 0 : value(text[i + 2]), d = pad >= 1 ? 0 : value(text[i + 3]);
    const unsigned triple = (unsigned(a) << 18) | (unsigned(b) << 12) | (unsigned(c) << 6) | unsigned(d);
    out += static_cast<char>(triple >> 16);
    if (pad < 2) out += static_cast<char>((triple >> 8) & 255);
    if (pad < 1) out += static_cast<char>(triple & 255);
  }
  return out;
}

std::string scriptSafeJson(const json& value) {
  std::string text = value.dump();
  replaceAll(text, "</", "<\\/");
  replaceAll(text, "<!--", "<\\u0021--");
  return text;
}

json exportData(const SceneService& service, std::size_t max_points) {
  json graph = service.graphJson();
  graph["capabilities"] = {{"query", false}, {"plan", false}};
  json leaves = json::object();
  for (const auto& node : service.graph().nodes)
    leaves[std::to_string(node.id)] = service.leavesJson(node.id)->at("boxes");
  return {{"graph", std::move(graph)},
          {"leaves", std::move(leaves)},
          {"cloud", base64Encode(service.cloudBytes(max_points))}};
}

std::string exportHtml(const SceneService& service, const ViewerFiles& viewer, std::size_t max_points) {
  const std::string& index = viewer.index_html;
  const std::size_t at = index.find(kViewerScriptTag);
  if (at == std::string::npos)
    throw InputError(fmt::format("the viewer's index.html ({}) has no {} line to inline the viewer into",
                                 viewer.origin, kViewerScriptTag));
  std::string out = index.substr(0, at);
  out += kDataOpen;
  out += scriptSafeJson(exportData(service, max_points));
  out += "</script>\n<script>\n";
  out += scriptSafeCode(viewer.viewer_js);
  out += "\n</script>";
  out += index.substr(at + kViewerScriptTag.size());
  return out;
}

std::string exportHtml(const SceneService& service, const fs::path& static_dir, std::size_t max_points) {
  return exportHtml(service, readViewerFiles(static_dir), max_points);
}

void writeHtmlExport(const SceneService& service, const ViewerFiles& viewer, const fs::path& out,
                     std::size_t max_points) {
  const std::string html = exportHtml(service, viewer, max_points);
  writeFileAtomic(out, [&](std::ostream& s) { s.write(html.data(), static_cast<std::streamsize>(html.size())); });
}

void writeHtmlExport(const SceneService& service, const fs::path& static_dir, const fs::path& out,
                     std::size_t max_points) {
  writeHtmlExport(service, readViewerFiles(static_dir), out, max_points);
}

std::string writeHtmlExport(const HtmlExportRequest& r) {
  ViewerSource source = chooseViewer(r.static_dir);
  const ViewerFiles viewer = source.embedded ? std::move(*source.embedded) : readViewerFiles(source.folder);
  SceneOptions options;
  options.cloud = r.cloud;
  options.enable_query = false;
  options.enable_plan = false;
  const SceneService service = SceneService::load(r.file, options);
  writeHtmlExport(service, viewer, r.out, r.max_points);
  return fmt::format("wrote {}: {} nodes, {} edges, {} cloud points ({} bytes; viewer from {})\n", r.out.string(),
                     service.graph().nodes.size(), service.graph().edges.size(),
                     std::min(r.max_points, service.cloud().size()), fs::file_size(r.out), viewer.origin);
}

json extractExportData(std::string_view html) {
  const std::size_t open = html.find(kDataOpen);
  if (open == std::string_view::npos) throw InputError("the page has no og-data script");
  const std::size_t start = open + kDataOpen.size();
  const std::size_t end = html.find("</script>", start);
  if (end == std::string_view::npos) throw InputError("the og-data script is not closed");
  try {
    return json::parse(html.substr(start, end - start));
  } catch (const json::exception& e) {  // syntax errors, numbers out of range (1e999)
    throw InputError(std::string("the og-data script is not JSON: ") + e.what());
  }
}

}  // namespace og
