#include "og/pipeline/batch.hpp"

#include <fmt/format.h>
#include <glob.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/core/hash.hpp"
#include "og/io/atomic_output.hpp"
#include "og/io/dataset.hpp"
#include "og/io/file_bytes.hpp"
#include "og/pipeline/build_scene.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace og {
namespace {

bool isScan(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec) && !detectDatasetFormat(p).empty();
}

bool isGlobPattern(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

fs::path resolveFrom(const fs::path& base, const std::string& value) {
  const fs::path p(value);
  return p.is_absolute() ? p : (base / p).lexically_normal();
}

/// Option values that name files are made absolute against the manifest's folder; keywords stay.
nlohmann::json resolveOptionPaths(nlohmann::json options, const fs::path& base) {
  for (auto& [key, value] : options.items()) {
    if (!value.is_string()) continue;
    const std::string v = value.get<std::string>();
    if (key == "config" || key == "clip" || key == "data") {
      value = resolveFrom(base, v).string();
    } else if (key == "perception") {
      if (v.starts_with("torchscript:")) value = "torchscript:" + resolveFrom(base, v.substr(12)).string();
      else if (v != "oracle" && v != "builtin") value = resolveFrom(base, v).string();
    } else if (key == "oracle_config" && v != "perfect") {
      value = resolveFrom(base, v).string();
    }
  }
  return options;
}

void checkOptions(const nlohmann::json& options, const std::string& where) {
  if (!options.is_object()) throw InputError(where, "build options must be a JSON object");
  const auto& names = batchBuildOptionNames();
  for (const auto& [key, value] : options.items()) {
    if (std::find(names.begin(), names.end(), key) == names.end())
      throw InputError(where, fmt::format("unknown build option '{}' (known: {})", key,
                                          fmt::join(names, ", ")));
    const bool ok = key == "config" ? (value.is_string() || value.is_object())
                    : key == "stride" ? (value.is_number_integer() && value.get<long long>() >= 1) || value == "auto"
                                      : value.is_string();
    if (!ok) throw InputError(where, fmt::format("build option '{}' has the wrong type", key));
  }
}

BatchScan scanAt(const fs::path& folder, const std::string& where) {
  if (!fs::exists(folder)) throw InputError(where, "scan " + folder.string() + " does not exist");
  if (!isScan(folder))
    throw InputError(where, folder.string() + " is not a scan folder (`octree-graph info` reads none of its layouts)");
  BatchScan scan;
  scan.path = fs::absolute(folder).lexically_normal();
  scan.name = scan.path.filename().string();
  return scan;
}

void readTextList(const fs::path& file, BatchManifest& m) {
  const fs::path base = fs::absolute(file).parent_path();
  std::istringstream in(readTextFile(file));
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::vector<std::string> parts;
    for (std::string w; words >> w;) parts.push_back(w);
    if (parts.empty()) continue;
    const std::string where = fmt::format("{}:{}", file.string(), number);
    if (parts.size() > 2) throw InputError(where, "expected 'PATH [CONFIG.json]'");
    BatchScan scan = scanAt(resolveFrom(base, parts[0]), where);
    if (parts.size() == 2) scan.options["config"] = resolveFrom(base, parts[1]).string();
    m.scans.push_back(std::move(scan));
  }
}

void readJsonList(const fs::path& file, BatchManifest& m) {
  const fs::path base = fs::absolute(file).parent_path();
  const nlohmann::json j = loadJsonFile(file);
  const std::string where = file.string();
  if (j.is_object() && j.contains("frames"))
    throw InputError(where, "is a dataset manifest (one scan): give its folder, or list it in a batch manifest");
  if (!j.is_object() || !j.contains("scans") || !j["scans"].is_array())
    throw InputError(where, "a batch manifest is an object with a \"scans\" array");
  for (const auto& [key, value] : j.items())
    if (key != "scans" && key != "options" && key != "version")
      throw InputError(where, "unknown key '" + key + "' (known: version, scans, options)");
  if (j.contains("options")) {
    checkOptions(j["options"], where + ": options");
    m.options = resolveOptionPaths(j["options"], base);
  }
  for (std::size_t i = 0; i < j["scans"].size(); ++i) {
    const nlohmann::json& e = j["scans"][i];
    const std::string at = fmt::format("{}: scans[{}]", where, i);
    if (e.is_string()) {
      m.scans.push_back(scanAt(resolveFrom(base, e.get<std::string>()), at));
      continue;
    }
    if (!e.is_object() || !e.contains("path") || !e["path"].is_string())
      throw InputError(at, "needs a \"path\" (or is a path string)");
    BatchScan scan = scanAt(resolveFrom(base, e["path"].get<std::string>()), at);
    nlohmann::json options = e;
    options.erase("path");
    if (options.contains("name")) {
      if (!options["name"].is_string() || options["name"].get<std::string>().empty())
        throw InputError(at, "\"name\" must be a non-empty string");
      scan.name = options["name"].get<std::string>();
      options.erase("name");
    }
    if (options.contains("gt")) {
      if (!options["gt"].is_string()) throw InputError(at, "\"gt\" must be a path");
      scan.gt = resolveFrom(base, options["gt"].get<std::string>());
      options.erase("gt");
    }
    checkOptions(options, at);
    scan.options = resolveOptionPaths(options, base);
    m.scans.push_back(std::move(scan));
  }
}

void readFolderOrGlob(const std::string& source, BatchManifest& m) {
  std::vector<fs::path> candidates;
  if (isGlobPattern(source) && !fs::exists(source)) {
    glob_t g{};
    const int rc = ::glob(source.c_str(), GLOB_NOSORT, nullptr, &g);
    if (rc == 0)
      for (std::size_t i = 0; i < g.gl_pathc; ++i) candidates.emplace_back(g.gl_pathv[i]);
    globfree(&g);
    candidates.erase(std::remove_if(candidates.begin(), candidates.end(),
                                    [](const fs::path& p) { return !isScan(p); }),
                     candidates.end());
    if (candidates.empty()) throw InputError(source, "the pattern matches no scan folder");
  } else if (isScan(source)) {
    candidates.emplace_back(source);
  } else if (fs::is_directory(source)) {
    for (const auto& e : fs::directory_iterator(source))
      if (isScan(e.path())) candidates.push_back(e.path());
    if (candidates.empty())
      throw InputError(source, "is neither a scan folder nor a folder of scan folders");
  } else {
    throw InputError(source, "does not exist");
  }
  std::sort(candidates.begin(), candidates.end());
  for (const auto& c : candidates) m.scans.push_back(scanAt(c, source));
}

std::string lastLine(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

std::string isoNow() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

double number(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

/// The headline figures of one evaluation's JSON output.
nlohmann::json headline(const std::string& kind, const nlohmann::json& j) {
  nlohmann::json h = nlohmann::json::object();
  const auto put = [&](const std::string& name, double v) {
    h[name] = std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  };
  if (kind == "instance" || kind == "agnostic") {
    const std::string p = kind == "instance" ? "" : "agnostic_";
    for (const char* k : {"ap", "ap50", "ap25"}) put(p + k, number(j, k));
  } else if (kind == "semantic") {
    for (const char* k : {"miou", "fmiou", "macc", "pacc"}) put(k, number(j, k));
  } else if (kind == "retrieval" && j.contains("overall")) {
    put("retrieval_acc@0.1", number(j["overall"], "acc_010"));
    put("retrieval_acc@0.25", number(j["overall"], "acc_025"));
    put("retrieval_bound@0.25", number(j["overall"], "bound_025"));
  } else if (kind == "planning" && j.contains("scores") && j.contains("thresholds")) {
    const auto& thresholds = j["thresholds"];
    for (const auto& s : j["scores"])
      if (s.value("representation", "") == "octree-graph" && s.value("algorithm", "") == "astar")
        for (std::size_t t = 0; t < s["success_rate"].size() && t < thresholds.size(); ++t)
          put(fmt::format("planning_sr@{:g}", thresholds[t].get<double>()),
              s["success_rate"][t].get<double>());
  }
  return h;
}

/// A step of one scan: a command line and, for an evaluation, its JSON output.
struct Step {
  std::string name;  ///< "build" or "eval <kind>"
  std::vector<std::string> args;
  std::string eval_kind;
  fs::path json;
};

struct Task {
  std::size_t scan = 0;
  std::vector<Step> steps;
  std::size_t next = 0;
  ScanRecord record;
  std::chrono::steady_clock::time_point step_start;
};

int cores() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

/// Starts `args` under `program` with stdout and stderr appended to `log`.
pid_t spawn(const fs::path& program, const std::vector<std::string>& args, const fs::path& log,
            int threads) {
  {
    std::ofstream header(log, std::ios::app);
    header << "$ octree-graph";
    for (const auto& a : args) header << ' ' << a;
    header << "\n";
  }
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "OMP_NUM_THREADS=", 16) != 0) env_strings.emplace_back(*e);
  if (const char* user = std::getenv("OMP_NUM_THREADS")) env_strings.push_back(std::string("OMP_NUM_THREADS=") + user);
  else env_strings.push_back("OMP_NUM_THREADS=" + std::to_string(threads));
  std::vector<char*> envp, argv;
  for (auto& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::string prog = program.string();
  std::vector<std::string> argv_strings{prog};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  for (auto& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  const int fd = ::open(log.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(log, std::string("cannot be written: ") + std::strerror(errno));
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd);
    throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // the batch's death ends its steps
    if (::getppid() != parent) ::_exit(127);
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
    ::execve(argv[0], argv.data(), envp.data());
    const std::string msg = std::string("error: cannot run ") + argv[0] + ": " + std::strerror(errno) + "\n";
    [[maybe_unused]] auto w = ::write(STDERR_FILENO, msg.data(), msg.size());
    ::_exit(127);
  }
  ::close(fd);
  return pid;
}

std::optional<ScanRecord> readRecord(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  try {
    return ScanRecord::fromJson(nlohmann::json::parse(readTextFile(file)));
  } catch (const std::exception&) {
    return std::nullopt;  // unreadable (an older format or damaged): run the scan again
  }
}

void writeRecord(const fs::path& file, const ScanRecord& r) {
  writeFileAtomic(file, [&](std::ostream& o) { o << r.toJson().dump(2) << "\n"; });
}

/// The batch record of scene outputs in `dir`, keyed by name.
std::map<std::string, ScanRecord> recordsIn(const fs::path& dir) {
  std::map<std::string, ScanRecord> out;
  std::error_code ec;
  if (!fs::is_directory(dir / "logs", ec)) return out;
  for (const auto& e : fs::directory_iterator(dir / "logs"))
    if (e.path().extension() == ".json" && !e.path().stem().string().ends_with(".config"))
      if (auto r = readRecord(e.path())) out[r->name] = *r;
  return out;
}

}  // namespace

nlohmann::json batchStride(const std::string& text) {
  const int n = parseStride(text, "--stride");
  return n == kAutoStride ? nlohmann::json("auto") : nlohmann::json(n);
}

const std::vector<std::string>& batchBuildOptionNames() {
  static const std::vector<std::string> names{"config",   "perception", "preset",  "stride",
                                              "protocol", "vocabulary", "semantic_vocabulary",
                                              "encoder",  "oracle_config", "clip",  "data"};
  return names;
}

const std::vector<std::string>& batchEvalKinds() {
  static const std::vector<std::string> kinds{"instance", "agnostic", "semantic", "retrieval",
                                              "planning"};
  return kinds;
}

BatchManifest readBatchManifest(std::span<const std::string> sources) {
  if (sources.empty()) throw InputError("batch needs at least one scan list, folder or pattern");
  BatchManifest m;
  for (const std::string& source : sources) {
    const fs::path p(source);
    std::error_code ec;
    if (fs::is_regular_file(p, ec) && p.extension() == ".json") readJsonList(p, m);
    else if (fs::is_regular_file(p, ec)) readTextList(p, m);
    else readFolderOrGlob(source, m);
  }
  if (m.scans.empty()) throw InputError(fmt::format("{}", fmt::join(sources, " ")), "lists no scan");
  std::set<std::string> names;
  for (const auto& s : m.scans) {
    if (s.name.find('/') != std::string::npos || s.name == "logs" || s.name.starts_with("."))
      throw InputError(s.path, "scan name '" + s.name + "' cannot be a folder of the batch output");
    if (!names.insert(s.name).second)
      throw InputError(fmt::format("{}", fmt::join(sources, " ")),
                       "two scans are named '" + s.name + "' (give one a \"name\" in a JSON manifest)");
  }
  return m;
}

Shard parseShard(const std::string& spec) {
  const auto slash = spec.find('/');
  Shard s;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t used = 0;
    s.index = std::stoi(spec.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("index");
    const std::string count = spec.substr(slash + 1);
    s.count = std::stoi(count, &used);
    if (used != count.size()) throw std::invalid_argument("count");
  } catch (const std::exception&) {
    throw InputError("--shard " + spec + ": expected K/N, e.g. 0/4 (shards 0 to N-1)");
  }
  if (s.count < 1 || s.index < 0 || s.index >= s.count)
    throw InputError("--shard " + spec + ": K must be in 0 … N-1 and N >= 1");
  return s;
}

std::optional<Shard> shardFromSlurm(const std::function<const char*(const char*)>& getenv) {
  const char* id = getenv("SLURM_ARRAY_TASK_ID");
  if (!id || !*id) return std::nullopt;
  const auto read = [&](const char* name, long fallback) {
    const char* v = getenv(name);
    if (!v || !*v) return fallback;
    char* end = nullptr;
    const long x = std::strtol(v, &end, 10);
    if (*end != '\0') throw InputError(fmt::format("{}={} is not an integer", name, v));
    return x;
  };
  const long task = read("SLURM_ARRAY_TASK_ID", 0);
  const long min = read("SLURM_ARRAY_TASK_MIN", 0);
  const long step = std::max(1L, read("SLURM_ARRAY_TASK_STEP", 1));
  const long max = read("SLURM_ARRAY_TASK_MAX", task);
  const long count = read("SLURM_ARRAY_TASK_COUNT", (max - min) / step + 1);
  Shard s{static_cast<int>((task - min) / step), static_cast<int>(count)};
  if (s.count < 1 || s.index < 0 || s.index >= s.count)
    throw InputError(fmt::format("Slurm array task {} (min {}, step {}) is not one of {} tasks",
                                 task, min, step, count));
  return s;
}

void BatchOptions::validate() const {
  if (program.empty()) throw InputError("batch: no program to run the scans with");
  if (out.empty()) throw InputError("batch needs --out");
  if (jobs < 1) throw InputError(fmt::format("--jobs {}: must be >= 1", jobs));
  if (threads_per_job < 0) throw InputError(fmt::format("--threads {}: must be >= 0", threads_per_job));
  for (const auto& k : eval)
    if (std::find(batchEvalKinds().begin(), batchEvalKinds().end(), k) == batchEvalKinds().end())
      throw InputError(fmt::format("--eval {}: unknown evaluation (known: {})", k,
                                   fmt::join(batchEvalKinds(), ", ")));
  checkOptions(build_options, "batch options");
}

std::string batchStartLine(const BatchManifest& manifest, const BatchOptions& o) {
  std::size_t in_shard = 0;
  for (std::size_t i = 0; i < manifest.scans.size(); ++i) in_shard += o.shard.contains(i);
  return fmt::format("batch: {} scans, shard {}/{} ({} scans){}, {} job(s) at a time\n", manifest.scans.size(),
                     o.shard.index, o.shard.count, in_shard, o.report_only ? ", report only" : "", o.jobs);
}

nlohmann::json ScanRecord::toJson() const {
  return {{"name", name},
          {"scan", scan.string()},
          {"gt", gt.string()},
          {"status", status},
          {"this_run", this_run},
          {"config_hash", config_hash},
          {"build_arguments", build_arguments},
          {"failed_step", failed_step},
          {"exit_code", exit_code},
          {"error", error},
          {"build_seconds", build_seconds},
          {"eval_seconds", eval_seconds},
          {"peak_rss_bytes", peak_rss_bytes},
          {"counts", counts},
          {"metrics", metrics},
          {"log", log.string()},
          {"finished", isoNow()}};
}

ScanRecord ScanRecord::fromJson(const nlohmann::json& j) {
  ScanRecord r;
  r.name = j.at("name").get<std::string>();
  r.scan = j.at("scan").get<std::string>();
  r.gt = j.value("gt", std::string());
  r.status = j.at("status").get<std::string>();
  r.this_run = j.value("this_run", std::string());
  r.config_hash = j.at("config_hash").get<std::string>();
  r.build_arguments = j.value("build_arguments", std::vector<std::string>{});
  r.failed_step = j.value("failed_step", std::string());
  r.exit_code = j.value("exit_code", 0);
  r.error = j.value("error", std::string());
  r.build_seconds = j.value("build_seconds", 0.0);
  r.eval_seconds = j.value("eval_seconds", 0.0);
  r.peak_rss_bytes = j.value("peak_rss_bytes", std::uint64_t{0});
  r.counts = j.value("counts", nlohmann::json::object());
  r.metrics = j.value("metrics", nlohmann::json::object());
  r.log = j.value("log", std::string());
  return r;
}

bool BatchSummary::shardSucceeded() const {
  for (std::size_t i = 0; i < scans.size(); ++i)
    if (shard.contains(i) && scans[i].status != "ok") return false;
  return true;
}

nlohmann::json BatchSummary::toJson() const {
  nlohmann::json rows = nlohmann::json::array();
  double build_seconds = 0.0;
  std::uint64_t peak = 0;
  for (const auto& s : scans) {
    nlohmann::json r = s.toJson();
    r.erase("finished");
    rows.push_back(std::move(r));
    if (s.status == "ok") build_seconds += s.build_seconds;
    peak = std::max(peak, s.peak_rss_bytes);
  }
  return {{"scans", rows},
          {"totals",
           {{"scans", scans.size()},
            {"ok", ok},
            {"failed", failed},
            {"pending", pending},
            {"build_seconds_ok", build_seconds},
            {"max_peak_rss_bytes", peak}}},
          {"run",
           {{"built", built},
            {"skipped", skipped},
            {"wall_seconds", wall_seconds},
            {"jobs", jobs},
            {"shard", fmt::format("{}/{}", shard.index, shard.count)},
            {"scans_per_hour", wall_seconds > 0 && built > 0
                                   ? nlohmann::json(3600.0 * double(built) / wall_seconds)
                                   : nlohmann::json()}}}};
}

std::string BatchSummary::csv() const {
  std::set<std::string> metric_names;
  for (const auto& s : scans)
    for (const auto& [k, v] : s.metrics.items()) metric_names.insert(k);
  const std::vector<std::string> counts{"frames", "vertices", "instances", "graph_nodes"};
  const auto quote = [](const std::string& v) {
    if (v.find_first_of(",\"\n") == std::string::npos) return v;
    std::string q = "\"";
    for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  };
  std::string out = "scene,status,this_run,build_seconds,eval_seconds,peak_rss_mb";
  for (const auto& c : counts) out += "," + c;
  for (const auto& m : metric_names) out += "," + m;
  out += ",failed_step,error,scan,log\n";
  for (const auto& s : scans) {
    out += fmt::format("{},{},{},{:.3f},{:.3f},{:.1f}", quote(s.name), s.status, quote(s.this_run),
                       s.build_seconds, s.eval_seconds, double(s.peak_rss_bytes) / (1024.0 * 1024.0));
    for (const auto& c : counts) {
      out += ',';
      if (s.counts.contains(c) && s.counts[c].is_number()) out += s.counts[c].dump();
    }
    for (const auto& m : metric_names) {
      out += ',';
      if (s.metrics.contains(m) && s.metrics[m].is_number())
        out += fmt::format("{:.4f}", s.metrics[m].get<double>());
    }
    out += fmt::format(",{},{},{},{}\n", quote(s.failed_step), quote(s.error), quote(s.scan.string()),
                       quote(s.log.string()));
  }
  return out;
}

std::vector<std::string> scanBuildArguments(const BatchScan& scan, const nlohmann::json& manifest_options,
                                            const BatchOptions& options,
                                            const fs::path& inline_config_file) {
  nlohmann::json merged = manifest_options.is_object() ? manifest_options : nlohmann::json::object();
  for (const nlohmann::json* layer : {&options.build_options, &scan.options})
    for (const auto& [k, v] : layer->items()) merged[k] = v;
  std::vector<std::string> args{"build", scan.path.string()};
  for (const std::string& name : batchBuildOptionNames()) {  // a fixed order: stable hashes
    if (!merged.contains(name)) continue;
    const nlohmann::json& v = merged[name];
    std::string flag = "--" + name;
    std::replace(flag.begin(), flag.end(), '_', '-');
    std::string value;
    if (name == "config" && v.is_object()) {
      writeFileAtomic(inline_config_file, [&](std::ostream& o) { o << v.dump(2) << "\n"; });
      value = inline_config_file.string();
    } else {
      value = v.is_string() ? v.get<std::string>() : v.dump();
    }
    args.push_back(flag);
    args.push_back(value);
  }
  return args;
}

std::string scanConfigHash(const BatchScan& scan, std::span<const std::string> build_arguments,
                           const BatchOptions& options) {
  std::string text = options.program_version + "\n" + scan.path.string() + "\n" + scan.gt.string() + "\n";
  for (std::size_t i = 0; i < build_arguments.size(); ++i) {
    text += build_arguments[i] + "\n";
    if (build_arguments[i] == "--config" && i + 1 < build_arguments.size()) {
      std::error_code ec;
      if (fs::is_regular_file(build_arguments[i + 1], ec)) text += readTextFile(build_arguments[i + 1]) + "\n";
    }
  }
  for (const auto& k : options.eval) text += "eval " + k + "\n";
  return fmt::format("{:016x}", hashString(text));
}

BatchSummary runBatch(const BatchManifest& manifest, const BatchOptions& options,
                      const BatchProgress& progress) {
  options.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path out = fs::absolute(options.out).lexically_normal();
  const fs::path logs = out / "logs";
  fs::create_directories(logs);
  const int threads = options.threads_per_job > 0 ? options.threads_per_job
                                                  : std::max(1, cores() / options.jobs);

  BatchSummary summary;
  summary.jobs = options.jobs;
  summary.shard = options.shard;
  summary.scans.resize(manifest.scans.size());
  std::vector<Task> tasks;
  for (std::size_t i = 0; i < manifest.scans.size(); ++i) {
    const BatchScan& scan = manifest.scans[i];
    ScanRecord fresh;
    fresh.name = scan.name;
    fresh.scan = scan.path;
    fresh.gt = scan.gt.empty() ? scan.path : scan.gt;
    fresh.log = logs / (scan.name + ".log");
    const fs::path record_file = logs / (scan.name + ".json");
    const std::optional<ScanRecord> previous = readRecord(record_file);
    fresh.build_arguments =
        scanBuildArguments(scan, manifest.options, options, logs / (scan.name + ".config.json"));
    fresh.config_hash = scanConfigHash(scan, fresh.build_arguments, options);

    ScanRecord& slot = summary.scans[i];
    const bool complete = previous && previous->status == "ok" &&
                          previous->config_hash == fresh.config_hash &&
                          fs::exists(out / scan.name / "report.json");
    if (options.report_only || !options.shard.contains(i)) {
      slot = previous ? *previous : fresh;
      // ok, but for another configuration or with its outputs gone: still to do
      if (previous && previous->status == "ok" && !complete) slot.status = "pending";
      slot.this_run = options.report_only ? "not run" : "other shard";
      continue;
    }
    if (complete && !options.force) {
      slot = *previous;
      slot.this_run = "skipped";
      ++summary.skipped;
      continue;
    }
    Task task;
    task.scan = i;
    task.record = fresh;
    std::vector<std::string> build = fresh.build_arguments;
    build.insert(build.end(), {"--out", (out / scan.name).string()});
    task.steps.push_back({"build", build, "", {}});
    const fs::path scene_out = out / scan.name;
    const fs::path gt = fresh.gt;
    std::vector<std::string> protocol;
    if (const auto it = std::find(build.begin(), build.end(), "--protocol"); it != build.end())
      protocol = {"--protocol", *(it + 1)};
    for (const std::string& kind : options.eval) {
      const fs::path json = scene_out / "eval" / (kind + ".json");
      std::vector<std::string> a;
      if (kind == "instance" || kind == "agnostic") {
        a = {"eval", "instance", "--pred", (scene_out / (kind == "instance" ? "pred" : "pred_agnostic")).string(),
             "--gt", gt.string()};
        if (kind == "agnostic") a.push_back("--class-agnostic");
        a.insert(a.end(), protocol.begin(), protocol.end());
      } else if (kind == "semantic") {
        a = {"eval", "semantic", "--pred", (scene_out / "vertex_labels.npy").string(), "--gt", gt.string()};
        a.insert(a.end(), protocol.begin(), protocol.end());
      } else {
        a = {"eval", kind, (scene_out / "scene.ogx").string(), "--gt", gt.string()};
      }
      a.insert(a.end(), {"--json", json.string()});
      task.steps.push_back({"eval " + kind, a, kind, json});
    }
    tasks.push_back(std::move(task));
  }

  // Run the tasks, `jobs` at a time; each task's steps one after the other.
  const std::size_t total = tasks.size();
  std::size_t next_task = 0, done = 0;
  std::map<pid_t, std::size_t> running;  // pid → task
  const auto finish = [&](Task& t) {
    ScanRecord& r = t.record;
    if (r.status == "ok") {
      try {
        const nlohmann::json report = nlohmann::json::parse(readTextFile(out / r.name / "report.json"));
        const auto& d = report.value("dataset", nlohmann::json::object());
        const auto& c = report.value("counts", nlohmann::json::object());
        r.counts = {{"frames", d.value("frames", 0)},
                    {"vertices", d.value("vertices", 0)},
                    {"instances", c.value("instances", 0)},
                    {"graph_nodes", c.value("graph_nodes", 0)}};
      } catch (const std::exception&) {
      }
    }
    r.this_run = r.status == "ok" ? "built" : "failed";
    writeRecord(logs / (r.name + ".json"), r);
    summary.scans[t.scan] = r;
    if (r.status == "ok") ++summary.built;
    ++done;
    if (progress) progress(r, done, total);
  };
  const auto startStep = [&](std::size_t ti) {
    Task& t = tasks[ti];
    if (t.next == 0) {
      std::ofstream(t.record.log, std::ios::trunc).close();
      removeStaleTemporaries(out / t.record.name);
    }
    const Step& step = t.steps[t.next];
    if (!step.json.empty()) fs::create_directories(step.json.parent_path());
    t.step_start = std::chrono::steady_clock::now();
    running[spawn(options.program, step.args, t.record.log, threads)] = ti;
  };
  while (next_task < tasks.size() || !running.empty()) {
    while (next_task < tasks.size() && running.size() < static_cast<std::size_t>(options.jobs)) {
      tasks[next_task].record.status = "ok";
      startStep(next_task++);
    }
    int status = 0;
    struct rusage usage {};
    const pid_t pid = ::wait4(-1, &status, 0, &usage);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("wait4 failed: ") + std::strerror(errno));
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const std::size_t ti = it->second;
    running.erase(it);
    Task& t = tasks[ti];
    const Step& step = t.steps[t.next];
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t.step_start).count();
    (step.eval_kind.empty() ? t.record.build_seconds : t.record.eval_seconds) += seconds;
    t.record.peak_rss_bytes = std::max<std::uint64_t>(t.record.peak_rss_bytes,
                                                      static_cast<std::uint64_t>(usage.ru_maxrss) * 1024);
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (code != 0) {
      t.record.status = "failed";
      t.record.failed_step = step.name;
      t.record.exit_code = code;
      t.record.error = WIFSIGNALED(status) ? fmt::format("killed by signal {}", WTERMSIG(status))
                                           : lastLine(t.record.log);
      finish(t);
      continue;
    }
    if (!step.eval_kind.empty()) {
      try {
        const nlohmann::json figures = headline(step.eval_kind, nlohmann::json::parse(readTextFile(step.json)));
        for (const auto& [k, v] : figures.items()) t.record.metrics[k] = v;
      } catch (const std::exception& e) {
        t.record.status = "failed";
        t.record.failed_step = step.name;
        t.record.error = std::string("unreadable result: ") + e.what();
        finish(t);
        continue;
      }
    }
    if (++t.next < t.steps.size()) startStep(ti);
    else finish(t);
  }

  for (const auto& r : summary.scans) {
    if (r.status == "ok") ++summary.ok;
    else if (r.status == "failed") ++summary.failed;
    else ++summary.pending;
  }
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  writeFileAtomic(out / "summary.json", [&](std::ostream& o) { o << summary.toJson().dump(2) << "\n"; });
  writeFileAtomic(out / "summary.csv", [&](std::ostream& o) { o << summary.csv(); });
  return summary;
}

bool isSceneOutputsFolder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_directory() && !isTemporaryOutput(e.path()) && fs::exists(e.path() / "report.json")) return true;
  return false;
}

std::vector<SceneOutput> sceneOutputs(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir, "is not a folder");
  const auto records = recordsIn(dir);
  std::vector<SceneOutput> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_directory() || isTemporaryOutput(e.path()) || !fs::exists(e.path() / "report.json")) continue;
    SceneOutput s;
    s.name = e.path().filename().string();
    s.output = e.path();
    if (const auto r = records.find(s.name); r != records.end()) {
      s.scan = r->second.scan;
      s.gt = r->second.gt;
    } else {
      try {
        const nlohmann::json report = nlohmann::json::parse(readTextFile(e.path() / "report.json"));
        s.scan = report.at("dataset").at("path").get<std::string>();
        s.gt = s.scan;
      } catch (const std::exception&) {
        throw InputError(e.path() / "report.json", "names no dataset path");
      }
    }
    out.push_back(std::move(s));
  }
  if (out.empty()) throw InputError(dir, "holds no scene outputs (subfolders with report.json)");
  std::sort(out.begin(), out.end(), [](const SceneOutput& a, const SceneOutput& b) { return a.name < b.name; });
  return out;
}

GroundTruthLocation sceneGroundTruth(const SceneOutput& scene, const fs::path& gt) {
  const auto at = [&](const fs::path& p) {
    return GroundTruthLocation{p, isScan(p) ? std::string() : scene.name};
  };
  if (gt.empty()) {
    if (scene.gt.empty()) throw InputError(scene.output, "no ground truth is known: give --gt");
    return at(scene.gt);
  }
  std::error_code ec;
  if (fs::is_regular_file(gt, ec) && (gt.extension() == ".json" || gt.extension() == ".txt")) {
    const std::vector<std::string> sources{gt.string()};
    for (const BatchScan& s : readBatchManifest(sources).scans)
      if (s.name == scene.name) return at(s.gt.empty() ? s.path : s.gt);
    throw InputError(gt, "lists no scan named '" + scene.name + "'");
  }
  if (fs::is_directory(gt / scene.name, ec)) return at(gt / scene.name);
  return at(gt);
}

std::string scanRecordLine(const ScanRecord& r, std::size_t done, std::size_t total) {
  if (r.status != "ok")
    return fmt::format("[{}/{}] {:<24} FAILED  at {} (exit {}): {}\n        log: {}\n", done, total, r.name,
                       r.failed_step, r.exit_code, r.error, r.log.string());
  std::string headlines;  // the figures a reader looks for first, when the scan was evaluated
  for (const char* key : {"ap50", "agnostic_ap50", "miou", "retrieval_acc@0.25", "planning_sr@0.25"})
    if (r.metrics.contains(key) && r.metrics[key].is_number())
      headlines += fmt::format("  {} {:.3f}", key, r.metrics[key].get<double>());
  return fmt::format("[{}/{}] {:<24} built   {:7.1f} s  {:6.0f} MB{}\n", done, total, r.name,
                     r.build_seconds + r.eval_seconds, double(r.peak_rss_bytes) / (1 << 20), headlines);
}

std::string BatchSummary::text(const std::filesystem::path& out, bool report_only, bool all) const {
  std::string t = fmt::format(
      "{} ok, {} failed, {} pending of {} scans; this run: {} built, {} skipped (complete) in {:.1f} s\n", ok, failed,
      pending, scans.size(), built, skipped, wall_seconds);
  t += "wrote " + (out / "summary.json").string() + " and summary.csv\n";
  if (!all) t += std::string("not every scan ") + (report_only ? "of the batch" : "of this shard") + " succeeded\n";
  return t;
}

}  // namespace og
