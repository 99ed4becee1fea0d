// `octree-graph serve` as a process (started, asked over loopback, stopped by a signal) and
// `octree-graph export-html`.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "../query/retrieval_scenes.hpp"
#include "og/graph/ogx.hpp"
#include "og/io/ply.hpp"
#include "og/perception/hash_text_encoder.hpp"
#include "og/server/export_html.hpp"
#include "testing.hpp"

// After Eigen: <resolv.h> (via httplib) defines _res, a name Eigen uses.
#include <httplib.h>

extern char** environ;

namespace og {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::runCli;
using ::testing::HasSubstr;

/// The octree-graph program: beside this test's folder in the build tree.
fs::path cliPath() {
  return fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "apps" / "octree-graph" / "octree-graph";
}

/// A running `octree-graph serve`: stdout through a pipe, stderr to a file.
class ServeProcess {
 public:
  ServeProcess(const std::vector<std::string>& args, const fs::path& err_file) {
    std::vector<std::string> argv{cliPath().string(), "serve"};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    int fds[2];
    if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    posix_spawn_file_actions_addopen(&actions, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int rc = posix_spawn(&pid_, cargv[0], &actions, nullptr, cargv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(fds[1]);
    out_ = fds[0];
    if (rc != 0) throw std::runtime_error("posix_spawn failed");
  }
  ~ServeProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    close(out_);
  }
  /// stdout up to the first newline, or up to the end when the process exits first.
  std::string readLine() {
    std::string line;
    char c = 0;
    while (true) {
      pollfd p{out_, POLLIN, 0};
      if (poll(&p, 1, 120'000) <= 0) break;  // a hung process fails the test, not the suite
      if (read(out_, &c, 1) != 1 || c == '\n') break;
      line += c;
    }
    return line;
  }
  /// The rest of stdout (after the process closed it).
  std::string readRest() {
    std::string rest;
    char buf[256];
    ssize_t n = 0;
    while ((n = read(out_, buf, sizeof buf)) > 0) rest.append(buf, static_cast<std::size_t>(n));
    return rest;
  }
  /// Sends a signal and returns the exit status (-1 when killed by a signal).
  int stop(int signal) {
    kill(pid_, signal);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
};

/// The study scene of the query CLI tests as an .ogx with hash-512 features.
class ServeCli : public ::testing::Test {
 protected:
  void SetUp() override {
    HashTextEncoder enc;
    OctreeGraph g = buildOctreeGraph(retrieval_test::labelledInputs(retrieval_test::studyObjects(), enc));
    g.metadata = R"({"encoder": "hash-512"})";
    saveOgx(g, dir_ / "study.ogx");
    fs::create_directories(dir_ / "web");
    testing::writeFileBytes(dir_ / "web" / "index.html", "<html><body>\n<script src=\"viewer.js\"></script>\n</body></html>\n");
    testing::writeFileBytes(dir_ / "web" / "viewer.js", "document.title = 'viewer';\n");
  }
  std::string ogx() const { return (dir_ / "study.ogx").string(); }
  std::string web() const { return (dir_ / "web").string(); }
  testing::TempDir dir_;
};

/// The port in serve's "serving http://127.0.0.1:PORT/" line; -1 when the line is not that.
int servingPort(const std::string& line) {
  const std::string prefix = "serving http://127.0.0.1:";
  if (line.rfind(prefix, 0) != 0 || line.size() < prefix.size() + 2 || line.back() != '/') return -1;
  const std::string digits = line.substr(prefix.size(), line.size() - prefix.size() - 1);
  if (digits.empty() || digits.size() > 5 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return -1;
  return std::stoi(digits);
}

TEST_F(ServeCli, ServesUntilSigterm) {
  ASSERT_TRUE(fs::exists(cliPath())) << cliPath();
  ServeProcess serve({ogx(), "--port", "0", "--static", web()}, dir_ / "err.txt");
  const std::string line = serve.readLine();
  const int port = servingPort(line);
  ASSERT_GT(port, 0) << line << "\n" << testing::readFileBytes(dir_ / "err.txt");
  httplib::Client client("127.0.0.1", port);
  client.set_read_timeout(120, 0);
  auto graph = client.Get("/api/graph");
  ASSERT_TRUE(graph);
  EXPECT_EQ(graph->status, 200);
  SceneOptions options;
  options.enable_plan = false;
  json expected = SceneService::load(ogx(), options).graphJson();
  expected["capabilities"]["plan"] = true;
  EXPECT_EQ(json::parse(graph->body), expected);
  auto query = client.Post("/api/query", R"({"text": "the chair closest to the door"})", "application/json");
  ASSERT_TRUE(query);
  EXPECT_EQ(json::parse(query->body)["best"], 3);
  auto index = client.Get("/");
  ASSERT_TRUE(index);
  EXPECT_THAT(index->body, HasSubstr("viewer.js"));
  EXPECT_EQ(serve.stop(SIGTERM), 0);
  EXPECT_EQ(serve.readRest(), "");  // exactly one line on stdout
  const std::string err = testing::readFileBytes(dir_ / "err.txt");
  EXPECT_THAT(err, HasSubstr("query: on"));
  EXPECT_THAT(err, HasSubstr("stopped (SIGTERM)"));
}

TEST_F(ServeCli, SigintAndACloud) {
  PlyMesh mesh;
  mesh.cloud.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  mesh.vertex_labels["instance"] = {1, 0, 3};
  writePly(dir_ / "instances.ply", mesh);
  ServeProcess serve({ogx(), "--port", "0", "--cloud", (dir_ / "instances.ply").string(), "--static", web(), "-q"},
                     dir_ / "err.txt");
  const std::string line = serve.readLine();
  const int port = servingPort(line);
  ASSERT_GT(port, 0) << line;
  httplib::Client client("127.0.0.1", port);
  auto cloud = client.Get("/api/cloud");
  ASSERT_TRUE(cloud);
  const SceneCloud c = decodeCloud(cloud->body);
  EXPECT_EQ(c.positions, mesh.cloud.positions);
  EXPECT_EQ(c.node_ids, (std::vector<std::int32_t>{1, -1, 3}));
  EXPECT_EQ(serve.stop(SIGINT), 0);
  EXPECT_EQ(testing::readFileBytes(dir_ / "err.txt"), "");  // --quiet
}

TEST_F(ServeCli, BadInputExits2) {
  auto r = runCli({"serve", (dir_ / "missing.ogx").string(), "--port", "0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("missing.ogx"));
  EXPECT_EQ(r.out, "");
  testing::writeFileBytes(dir_ / "bad.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n");
  r = runCli({"serve", ogx(), "--port", "0", "--cloud", (dir_ / "bad.ply").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("bad.ply"));
  r = runCli({"serve", ogx(), "--port", "70000"});
  EXPECT_EQ(r.exit_code, 2);
  r = runCli({"serve", ogx(), "--host", "192.0.2.1", "--port", "0"});  // not an address of this machine
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("cannot listen on 192.0.2.1:0"));

  // A port in use.
  ServeProcess first({ogx(), "--port", "0", "--static", web(), "-q"}, dir_ / "err.txt");
  const std::string line = first.readLine();
  const int port = servingPort(line);
  ASSERT_GT(port, 0) << line;
  r = runCli({"serve", ogx(), "--port", std::to_string(port)});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("cannot listen on 127.0.0.1:" + std::to_string(port)));
  EXPECT_EQ(first.stop(SIGTERM), 0);

  const auto help = runCli({"serve", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("serving http://HOST:PORT/"));
  EXPECT_THAT(help.out, HasSubstr("--static"));
}

TEST_F(ServeCli, ExportHtmlRoundTrip) {
  const fs::path out = dir_ / "study.html";
  auto r = runCli({"export-html", ogx(), out.string(), "--static", web(), "--max-points", "300"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("wrote " + out.string() + ": 17 nodes"));
  const std::string html = testing::readFileBytes(out);
  EXPECT_THAT(html, HasSubstr("<script>\ndocument.title = 'viewer';\n"));
  EXPECT_EQ(html.find("src=\"viewer.js\""), std::string::npos);
  const json data = extractExportData(html);
  SceneOptions options;
  options.enable_query = false;
  options.enable_plan = false;
  const SceneService service = SceneService::load(ogx(), options);
  // The graph is GET /api/graph of the same scene, with query and plan off.
  EXPECT_EQ(data["graph"], service.graphJson());
  EXPECT_EQ(data["graph"]["capabilities"], json({{"query", false}, {"plan", false}}));
  EXPECT_EQ(data["leaves"]["3"], service.leavesJson(3)->at("boxes"));
  EXPECT_EQ(base64Decode(data["cloud"].get<std::string>()), service.cloudBytes(300));
}

// Without --static or $OG_WEB_DIR the page carries the viewer compiled into the program, from
// any working directory; serve says which viewer it serves.
TEST_F(ServeCli, ExportHtmlUsesTheViewerInsideTheProgram) {
  const fs::path dist = fs::path(OG_SOURCE_DIR) / "web" / "dist";
  if (!fs::exists(dist / "viewer.js")) GTEST_SKIP() << "the viewer is not built (scripts/build-web)";
  ::unsetenv("OG_WEB_DIR");
  const fs::path out = dir_ / "inside.html";
  const fs::path cwd = fs::current_path();
  fs::current_path(dir_.path());
  const auto r = runCli({"export-html", ogx(), out.string(), "--max-points", "100"});
  fs::current_path(cwd);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("viewer from the program"));
  const std::string html = testing::readFileBytes(out);
  EXPECT_EQ(html.find("src=\"viewer.js\""), std::string::npos);
  EXPECT_GT(html.size(), fs::file_size(dist / "viewer.js"));
  EXPECT_EQ(extractExportData(html)["graph"]["nodes"].size(), 17u);
  const auto help = runCli({"export-html", "--help"});
  EXPECT_THAT(help.out, HasSubstr("the viewer compiled into the program"));
}

TEST_F(ServeCli, ExportHtmlErrors) {
  const fs::path out = dir_ / "out.html";
  fs::create_directories(dir_ / "empty");
  auto r = runCli({"export-html", ogx(), out.string(), "--static", (dir_ / "empty").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("viewer not built: run scripts/build-web"));
  EXPECT_FALSE(fs::exists(out));
  r = runCli({"export-html", (dir_ / "missing.ogx").string(), out.string(), "--static", web()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("missing.ogx"));
  EXPECT_FALSE(fs::exists(out));
  r = runCli({"export-html", ogx(), out.string(), "--static", web(), "--max-points", "0"});
  EXPECT_EQ(r.exit_code, 2);
  r = runCli({"export-html", ogx(), (dir_ / "no-such-dir" / "out.html").string(), "--static", web()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace og
