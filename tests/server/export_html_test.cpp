#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "og/core/error.hpp"
#include "og/server/export_html.hpp"
#include "server_fixtures.hpp"
#include "testing.hpp"

namespace og {
namespace {

using nlohmann::json;
using server_test::studyService;
using ::testing::HasSubstr;

std::size_t count(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

TEST(Base64, RoundTripsEveryTailLength) {
  EXPECT_EQ(base64Encode(""), "");
  EXPECT_EQ(base64Encode("f"), "Zg==");
  EXPECT_EQ(base64Encode("fo"), "Zm8=");
  EXPECT_EQ(base64Encode("foo"), "Zm9v");
  EXPECT_EQ(base64Encode("foobar"), "Zm9vYmFy");
  std::string bytes;
  for (int k = 0; k < 300; ++k) {
    EXPECT_EQ(base64Decode(base64Encode(bytes)), bytes) << k;
    bytes += static_cast<char>((k * 37) & 255);
  }
  EXPECT_THROW(base64Decode("abc"), InputError);
  EXPECT_THROW(base64Decode("ab!="), InputError);
  EXPECT_THROW(base64Decode("a=bc"), InputError);
}

TEST(ExportHtml, ScriptSafeJson) {
  const json value = {{"caption", "a </script><!-- sign"}, {"x", "</"}};
  const std::string text = scriptSafeJson(value);
  EXPECT_EQ(text.find("</"), std::string::npos) << text;
  EXPECT_EQ(text.find("<!--"), std::string::npos) << text;
  EXPECT_EQ(json::parse(text), value);
}

class ExportHtmlPage : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::writeFileBytes(dir_ / "index.html",
                            "<!doctype html>\n<html><body>\n<script src=\"viewer.js\"></script>\n</body></html>\n");
    testing::writeFileBytes(dir_ / "viewer.js", "(function(){var s='</script>';console.log(s);})();\n");
  }
  testing::TempDir dir_;
};

TEST_F(ExportHtmlPage, InlinesDataAndScript) {
  const SceneService& s = studyService();
  const std::string html = exportHtml(s, dir_.path(), 500);
  EXPECT_EQ(html.find("src=\"viewer.js\""), std::string::npos);
  EXPECT_EQ(html.rfind("<!doctype html>\n<html><body>\n<script id=\"og-data\" type=\"application/json\">", 0), 0u);
  EXPECT_THAT(html, HasSubstr("</script>\n<script>\n(function(){var s='<\\/script>';console.log(s);})();\n\n</script>\n</body></html>\n"));
  EXPECT_EQ(count(html, "</script>"), 2u);
  const json data = extractExportData(html);
  json graph = s.graphJson();
  graph["capabilities"] = {{"query", false}, {"plan", false}};
  EXPECT_EQ(data["graph"], graph);
  ASSERT_EQ(data["leaves"].size(), s.graph().nodes.size());
  for (const auto& node : s.graph().nodes)
    EXPECT_EQ(data["leaves"][std::to_string(node.id)], s.leavesJson(node.id)->at("boxes")) << node.id;
  const std::string cloud = base64Decode(data["cloud"].get<std::string>());
  EXPECT_EQ(cloud, s.cloudBytes(500));
  EXPECT_EQ(decodeCloud(cloud).size(), 500u);
  EXPECT_EQ(data.size(), 3u);
}

TEST_F(ExportHtmlPage, WritesAtomicallyAndExplainsAMissingViewer) {
  const SceneService& s = studyService();
  writeHtmlExport(s, dir_.path(), dir_ / "out.html", 50);
  EXPECT_EQ(testing::readFileBytes(dir_ / "out.html"), exportHtml(s, dir_.path(), 50));

  std::filesystem::remove(dir_ / "viewer.js");
  try {
    writeHtmlExport(s, dir_.path(), dir_ / "again.html");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("viewer not built: run scripts/build-web"));
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ / "again.html"));

  testing::writeFileBytes(dir_ / "viewer.js", "1;");
  testing::writeFileBytes(dir_ / "index.html", "<html><script src='viewer.js'></script></html>");
  try {
    exportHtml(s, dir_.path());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("has no <script src=\"viewer.js\"></script> line"));
  }
  EXPECT_THROW(extractExportData("<html></html>"), InputError);
}

}  // namespace
}  // namespace og
