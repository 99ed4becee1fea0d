// The HTTP API over loopback: a Server on a free port in this process, httplib clients.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <unistd.h>
#include <filesystem>
#include <thread>

#include "og/core/error.hpp"
#include "og/server/export_html.hpp"
#include "og/server/server.hpp"
#include "server_fixtures.hpp"
#include "testing.hpp"

// After Eigen: <resolv.h> (via httplib) defines _res, a name Eigen uses.
#include <httplib.h>

namespace og {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using server_test::studyService;
using server_test::withoutTimes;
using ::testing::HasSubstr;

/// A static folder (index.html, viewer.js, css/app.css, a symlink out) beside a secret file,
/// and a server of the study scene on a free loopback port.
class ServerHttp : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    const fs::path web = dir_->path() / "web";
    fs::create_directories(web / "css");
    testing::writeFileBytes(web / "index.html", "<!doctype html><title>og</title><script src=\"viewer.js\"></script>\n");
    testing::writeFileBytes(web / "viewer.js", "console.log('viewer');\n");
    testing::writeFileBytes(web / "css" / "app.css", "body{margin:0}\n");
    testing::writeFileBytes(dir_->path() / "secret.txt", "TOP SECRET\n");
    fs::create_symlink(dir_->path() / "secret.txt", web / "link.txt");
    ServerConfig config;
    config.port = 0;
    config.static_dir = web;
    server_ = new Server(studyService(), config);
    server_->start();
  }
  static void TearDownTestSuite() {
    server_->stop();
    delete server_;
    delete dir_;
  }
  static httplib::Client client() {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_url_encode(false);  // send paths exactly as written
    c.set_read_timeout(120, 0);
    return c;
  }
  static json post(const std::string& path, const json& body, int expected_status = 200) {
    auto r = client().Post(path.c_str(), body.dump(), "application/json");
    EXPECT_TRUE(r) << path;
    if (!r) return {};
    EXPECT_EQ(r->status, expected_status) << path << " " << body << " → " << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
    return json::parse(r->body);
  }
  static void expectError(const httplib::Result& r, int status, const std::string& part) {
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, status) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
    const json j = json::parse(r->body);
    ASSERT_TRUE(j.contains("error")) << r->body;
    EXPECT_THAT(j["error"].get<std::string>(), HasSubstr(part));
    EXPECT_EQ(j.size(), 1u);
  }
  static void expectStillServing() {
    auto r = client().Get("/api/graph");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    EXPECT_EQ(r->body, studyService().graphBody());
  }
  static testing::TempDir* dir_;
  static Server* server_;
};
testing::TempDir* ServerHttp::dir_ = nullptr;
Server* ServerHttp::server_ = nullptr;

TEST_F(ServerHttp, Graph) {
  auto r = client().Get("/api/graph");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
  EXPECT_EQ(r->get_header_value("X-Content-Type-Options"), "nosniff");
  EXPECT_EQ(json::parse(r->body), studyService().graphJson());
  EXPECT_EQ(server_->url(), "http://127.0.0.1:" + std::to_string(server_->port()) + "/");
  expectError(client().Get("/api/graph?x=1"), 400, "unknown parameter \"x\"");
}

TEST_F(ServerHttp, Leaves) {
  auto r = client().Get("/api/nodes/7/leaves");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(json::parse(r->body), *studyService().leavesJson(7));
  expectError(client().Get("/api/nodes/99/leaves"), 404, "no node with id 99");
  expectError(client().Get("/api/nodes/99999999999/leaves"), 400, "node id must be a non-negative integer");
  expectError(client().Get("/api/nodes/-1/leaves"), 400, "node id must be a non-negative integer");
  expectError(client().Get("/api/nodes/abc/leaves"), 400, "node id must be a non-negative integer (got \"abc\")");
  expectError(client().Get("/api/nodes/7/leaves/x"), 404, "no API endpoint");
  expectStillServing();
}

TEST_F(ServerHttp, Cloud) {
  auto r = client().Get("/api/cloud?max_points=1000");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/octet-stream");
  EXPECT_EQ(r->body, studyService().cloudBytes(1000));
  EXPECT_EQ(decodeCloud(r->body).size(), 1000u);
  auto all = client().Get("/api/cloud");
  ASSERT_TRUE(all);
  EXPECT_EQ(all->body, studyService().cloudBytes(kDefaultCloudPoints));
  for (const char* bad : {"0", "5000001", "abc", "-5", "1.5"})
    expectError(client().Get((std::string("/api/cloud?max_points=") + bad).c_str()), 400,
                "max_points must be an integer in 1..5000000");
  expectError(client().Get("/api/cloud?max_points=5&max_points=6"), 400, "given twice");
  expectError(client().Get("/api/cloud?points=5"), 400, "unknown parameter \"points\"");
  expectStillServing();
}

TEST_F(ServerHttp, Query) {
  const json body = {{"text", "the cup on the table closest to the door"}, {"top_k", 3}};
  const json r = post("/api/query", body);
  EXPECT_EQ(r, studyService().query(body));
  EXPECT_EQ(r["best"], 13);
  EXPECT_EQ(r["answers"].size(), 2u);  // the two cups
  expectError(client().Post("/api/query", "{\"text\": ", "application/json"), 400, "malformed JSON");
  expectError(client().Post("/api/query", "", "application/json"), 400, "malformed JSON");
  expectError(client().Post("/api/query", R"({"text": ["chair"]})", "application/json"), 400, "text must be a string");
  expectError(client().Post("/api/query", R"({"text": "chair", "top_k": 1000})", "application/json"), 400,
              "top_k must be an integer in 1..50");
  expectError(client().Post("/api/query", R"({"text": "chair", "k": 1})", "application/json"), 400,
              "unknown field \"k\"");
  expectError(client().Post("/api/query", R"({"text": "chair"})", "text/plain"), 415, "Content-Type");
  expectError(client().Post("/api/query", "text=chair", "application/x-www-form-urlencoded"), 415, "Content-Type");
  expectError(client().Post("/api/query?x=1", R"({"text": "chair"})", "application/json"), 400,
              "unknown parameter \"x\"");
  expectError(client().Post("/api/query", "{\"text\": \"\xff\xfe\"}", "application/json"), 400, "malformed JSON");
  expectError(client().Post("/api/query", R"({"text": "the of the"})", "application/json"), 422, "not understood");
  // Over the 64 KiB body limit.
  const std::string big = json{{"text", std::string(100 * 1024, 'a')}}.dump();
  expectError(client().Post("/api/query", big, "application/json"), 413, "too large");
  expectError(client().Get("/api/query"), 405, "GET is not allowed on /api/query");
  expectError(client().Delete("/api/graph"), 405, "DELETE is not allowed");
  expectStillServing();
}

TEST_F(ServerHttp, Plan) {
  const json body = {{"from", {3.5, -0.5, 0}}, {"to_query", "the door"}, {"algorithm", "jps"}};
  const json r = post("/api/plan", body);
  EXPECT_EQ(withoutTimes(r), withoutTimes(studyService().plan(body)));
  EXPECT_EQ(r["found"], true);
  EXPECT_EQ(r["goal_node"], 6);
  EXPECT_EQ(r["algorithm"], "jps");
  const json none = post("/api/plan", {{"from", {3.5, -0.5, 0}}, {"to", {0.5, 0.5, 0}}});
  EXPECT_EQ(none["found"], false);
  EXPECT_FALSE(none["message"].get<std::string>().empty());
  expectError(client().Post("/api/plan", R"({"from": [0, 0], "to": [1, 1, 0]})", "application/json"), 400,
              "from must be [x, y, z]");
  expectError(client().Post("/api/plan", R"({"from": [0, 0, 0], "to": [100, 1, 0]})", "application/json"), 400,
              "outside the map");
  expectError(client().Post("/api/plan", R"({"from": [0, 0, 0], "to": [1e400, 1, 0]})", "application/json"), 400,
              "malformed JSON");
  expectError(client().Post("/api/plan", R"({"from": [0, 0, 0], "to_node": 4000})", "application/json"), 404,
              "no node with id 4000");
  expectStillServing();
}

TEST_F(ServerHttp, StaticFiles) {
  auto index = client().Get("/");
  ASSERT_TRUE(index);
  EXPECT_EQ(index->status, 200);
  EXPECT_EQ(index->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_THAT(index->body, HasSubstr("<script src=\"viewer.js\"></script>"));
  auto js = client().Get("/viewer.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200);
  EXPECT_EQ(js->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(js->body, "console.log('viewer');\n");
  auto css = client().Get("/css/app.css");
  ASSERT_TRUE(css);
  EXPECT_EQ(css->get_header_value("Content-Type"), "text/css; charset=utf-8");
  expectError(client().Get("/missing.js"), 404, "not found");
  expectError(client().Get("/css"), 404, "not found");
  expectError(client().Get("/api/unknown"), 404, "no API endpoint /api/unknown");
}

TEST_F(ServerHttp, NoPathLeavesTheStaticFolder) {
  for (const char* path :
       {"/../CMakeLists.txt", "/../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E/secret.txt", "/css/../../secret.txt",
        "/css/%2e%2e/%2e%2e/secret.txt", "/..%2fsecret.txt", "/%2e%2e%2fsecret.txt", "/..%5csecret.txt",
        "/link.txt", "//etc/passwd", "/%2fetc%2fpasswd", "/./index.html", "/index.html%00.js",
        "/C:%5cwindows", "/....//secret.txt"}) {
    auto r = client().Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path;
    EXPECT_THAT(r->body, ::testing::Not(HasSubstr("SECRET"))) << path;
    EXPECT_THAT(r->body, ::testing::Not(HasSubstr("root:"))) << path;
  }
  expectStillServing();
}

TEST_F(ServerHttp, ConcurrentClients) {
  const std::vector<json> bodies = {
      {{"text", "the chair closest to the door"}},
      {{"text", "the cup on the table closest to the door"}, {"top_k", 2}},
      {{"text", "the book on the desk"}},
      {{"text", "the lamp"}},
  };
  std::vector<json> expected;
  for (const auto& b : bodies) expected.push_back(studyService().query(b));
  const json plan_body = {{"from", {3.5, -0.5, 0}}, {"to", {-1.5, 3.0, 0}}};
  const json plan_expected = withoutTimes(studyService().plan(plan_body));
  std::atomic<int> good{0};
  std::vector<std::thread> threads;
  constexpr int kThreads = 8, kRounds = 6;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      httplib::Client c("127.0.0.1", server_->port());
      c.set_read_timeout(120, 0);
      for (int k = 0; k < kRounds; ++k) {
        const std::size_t q = static_cast<std::size_t>(t + k) % bodies.size();
        auto r = c.Post("/api/query", bodies[q].dump(), "application/json");
        if (r && r->status == 200 && json::parse(r->body) == expected[q]) ++good;
        if (k % 3 == 0) {
          auto p = c.Post("/api/plan", plan_body.dump(), "application/json");
          if (p && p->status == 200 && withoutTimes(json::parse(p->body)) == plan_expected) ++good;
        }
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(good.load(), kThreads * (kRounds + 2));
}

TEST(ServerSetup, MissingViewerAndBusyPort) {
  testing::TempDir empty;
  ServerConfig config;
  config.port = 0;
  config.static_dir = empty.path();
  Server server(studyService(), config);
  server.start();
  httplib::Client c("127.0.0.1", server.port());
  auto r = c.Get("/");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503);
  EXPECT_THAT(r->body, HasSubstr("run scripts/build-web"));
  EXPECT_EQ(c.Get("/api/graph")->status, 200);

  ServerConfig same = config;
  same.port = server.port();
  Server second(studyService(), same);
  try {
    second.bind();
    FAIL() << "bound a port in use";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot listen on 127.0.0.1:" + std::to_string(server.port())));
  }
  server.stop();
  EXPECT_FALSE(c.Get("/api/graph"));
}

// A viewer held in memory (the one compiled into the program) answers "/", "/index.html" and
// "/viewer.js"; nothing else of a folder is served.
TEST(ServerSetup, ViewerFromMemory) {
  ServerConfig config;
  config.port = 0;
  config.viewer = ViewerFiles{"<!doctype html><title>in memory</title>", "console.log(1);", "test"};
  Server server(studyService(), config);
  server.start();
  httplib::Client c("127.0.0.1", server.port());
  for (const char* path : {"/", "/index.html"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << path;
    EXPECT_EQ(r->body, config.viewer->index_html);
    EXPECT_EQ(r->get_header_value("Content-Type"), "text/html; charset=utf-8");
  }
  auto js = c.Get("/viewer.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->body, config.viewer->viewer_js);
  EXPECT_EQ(js->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(c.Get("/css/app.css")->status, 404);
  EXPECT_EQ(c.Get("/api/graph")->status, 200);
  server.stop();
}

// The program carries the viewer scripts/build-web made (web/dist), byte for byte.
TEST(EmbeddedViewer, IsTheSourceTreesBuiltViewer) {
  const fs::path dist = fs::path(OG_SOURCE_DIR) / "web" / "dist";
  if (!fs::exists(dist / "index.html") || !fs::exists(dist / "viewer.js")) {
    EXPECT_FALSE(embeddedViewer()) << "no web/dist, yet a viewer is compiled in";
    GTEST_SKIP() << "the viewer is not built (scripts/build-web)";
  }
  const auto viewer = embeddedViewer();
  ASSERT_TRUE(viewer);
  EXPECT_EQ(viewer->index_html, testing::readFileBytes(dist / "index.html"));
  EXPECT_EQ(viewer->viewer_js, testing::readFileBytes(dist / "viewer.js"));
  EXPECT_NE(viewer->index_html.find(kViewerScriptTag), std::string::npos);
}

TEST(ViewerFiles, MissingFilesSayHowToBuildThem) {
  testing::TempDir empty;
  try {
    readViewerFiles(empty.path());
    FAIL() << "read a viewer from an empty folder";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("index.html"));
    EXPECT_THAT(e.what(), HasSubstr("viewer not built: run scripts/build-web"));
  }
}

TEST(ServerSetup, ConfigValidation) {
  ServerConfig c;
  EXPECT_NO_THROW(c.validate());
  c.threads = 0;
  EXPECT_THROW(c.validate(), ConfigError);
  c = {};
  c.port = 70000;
  EXPECT_THROW(Server(studyService(), c), ConfigError);
  c = {};
  c.host = "";
  EXPECT_THROW(c.validate(), ConfigError);
  c = {};
  c.max_body_bytes = 10;
  EXPECT_THROW(c.validate(), ConfigError);
}

TEST(ServerSetup, ContentTypesAndStaticFileResolution) {
  EXPECT_EQ(contentTypeFor("a/index.HTML"), "text/html; charset=utf-8");
  EXPECT_EQ(contentTypeFor("viewer.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(contentTypeFor("x.json"), "application/json");
  EXPECT_EQ(contentTypeFor("x.png"), "image/png");
  EXPECT_EQ(contentTypeFor("x.svg"), "image/svg+xml");
  EXPECT_EQ(contentTypeFor("x.bin"), "application/octet-stream");
  testing::TempDir dir;
  fs::create_directories(dir / "web" / "a");
  testing::writeFileBytes(dir / "web" / "index.html", "i");
  testing::writeFileBytes(dir / "web" / "a" / "b.js", "b");
  const fs::path root = fs::canonical(dir / "web");
  EXPECT_EQ(staticFile(root, "/"), root / "index.html");
  EXPECT_EQ(staticFile(root, "/a/b.js"), root / "a" / "b.js");
  EXPECT_FALSE(staticFile(root, "/a"));
  EXPECT_FALSE(staticFile(root, "/a/../index.html"));
  EXPECT_FALSE(staticFile(root, "a/b.js"));
  EXPECT_FALSE(staticFile(root, "/a//b.js"));
  EXPECT_FALSE(staticFile(root, "/a/b.js/"));
  EXPECT_FALSE(staticFile({}, "/"));
}


// `serve` stops on SIGINT or SIGTERM: blocked first, then taken by the wait.
TEST(StopSignals, TheWaitReceivesABlockedSignal) {
  sigset_t before;
  pthread_sigmask(SIG_SETMASK, nullptr, &before);
  blockStopSignals();
  kill(getpid(), SIGTERM);  // pending, not delivered: the test goes on
  EXPECT_EQ(waitForStopSignal(), "SIGTERM");
  std::thread([] { kill(getpid(), SIGINT); }).join();  // the process's signal waits for the waiter
  EXPECT_EQ(waitForStopSignal(), "SIGINT");
  pthread_sigmask(SIG_SETMASK, &before, nullptr);
}

}  // namespace
}  // namespace og
