#pragma once
// Many scans at once: scan lists, shards (one per Slurm array task), resumable per-scan builds
// and evaluations run as child processes, per-scan records and a dataset summary
// (docs/batch.md).
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace og {

/// One scan of a batch.
struct BatchScan {
  std::string name;             ///< its folder under the batch output (unique)
  std::filesystem::path path;   ///< the scan, in any layout `build` reads
  std::filesystem::path gt;     ///< ground truth for evaluation; empty = the scan itself
  /// Build options of this scan by `build` flag name without dashes ("preset", "perception",
  /// "stride", "config" (a file or an inline object), …); they override the batch's.
  nlohmann::json options = nlohmann::json::object();
};

/// The scans of a batch and the options the manifest gives them all.
struct BatchManifest {
  std::vector<BatchScan> scans;
  nlohmann::json options = nlohmann::json::object();  ///< the JSON manifest's "options"
};

/// A `--stride` value as build options hold it: "auto" or the integer (InputError otherwise).
nlohmann::json batchStride(const std::string& text);

/// The `build` options a manifest or the batch command may set (names without dashes).
const std::vector<std::string>& batchBuildOptionNames();

/// Reads scan lists; each source is one of
/// - a text file: one scan per line, `PATH [CONFIG.json]` (a build config), `#` comments;
/// - a JSON file `{"scans": [{"path", "name", "gt", <build options>}, …], "options": {…}}`;
/// - a scan folder (one scan), or a folder whose subfolders are scans (each one, by name);
/// - a glob pattern (`scans/scene*_00`): the matching scan folders, sorted.
/// Relative paths in a file are relative to the file's folder. A scan's name is its folder's
/// name unless given. Throws InputError naming the source for an empty list, a missing scan,
/// a duplicate name, an unknown key or a bad value.
BatchManifest readBatchManifest(std::span<const std::string> sources);

/// Shard `index` of `count` (0 ≤ index < count): the scans i with i mod count = index.
struct Shard {
  int index = 0;
  int count = 1;
  bool contains(std::size_t scan) const {
    return static_cast<int>(scan % static_cast<std::size_t>(count)) == index;
  }
};

/// "K/N" → Shard{K, N}. Throws InputError for anything else or K ≥ N.
Shard parseShard(const std::string& spec);

/// The shard of a Slurm array task: (SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN) /
/// SLURM_ARRAY_TASK_STEP of SLURM_ARRAY_TASK_COUNT; nullopt outside an array job. `getenv`
/// reads the environment (replaceable for tests). Throws InputError for inconsistent values.
std::optional<Shard> shardFromSlurm(
    const std::function<const char*(const char*)>& getenv = [](const char* n) { return std::getenv(n); });

/// Evaluations a batch can run per scan, in order: instance (class-aware AP of pred/),
/// agnostic (class-agnostic AP of pred_agnostic/), semantic (vertex_labels.npy), retrieval and
/// planning (scene.ogx).
const std::vector<std::string>& batchEvalKinds();

/// How a batch runs.
struct BatchOptions {
  std::filesystem::path program;   ///< the octree-graph executable each step runs
  std::string program_version;     ///< part of every scan's config hash
  std::filesystem::path out;       ///< DIR: DIR/<scan>/ outputs, DIR/logs/, DIR/summary.*
  /// Build options for every scan (the command's flags): above the manifest's "options",
  /// below each scan's own.
  nlohmann::json build_options = nlohmann::json::object();
  std::vector<std::string> eval;   ///< batchEvalKinds() to run after each build
  int jobs = 1;                    ///< scans at once
  int threads_per_job = 0;         ///< OMP_NUM_THREADS of each step; 0 = cores / jobs
  Shard shard;
  bool force = false;              ///< rebuild scans that are complete too
  bool report_only = false;        ///< run nothing; collect the records into the summary

  void validate() const;
};

/// The line a batch starts with: scans, shard, scans in the shard, jobs.
std::string batchStartLine(const BatchManifest& manifest, const BatchOptions& options);

/// What is known about one scan of a batch (DIR/logs/<name>.json).
struct ScanRecord {
  std::string name;
  std::filesystem::path scan, gt;
  /// "ok" (outputs complete for config_hash), "failed" or "pending" (never run).
  std::string status = "pending";
  /// This run: "built", "skipped" (complete for the same config), "failed", "other shard",
  /// "not run" (report only).
  std::string this_run;
  std::string config_hash;
  std::vector<std::string> build_arguments;  ///< after `octree-graph`, without --out
  std::string failed_step;                   ///< "build" or "eval <kind>"
  int exit_code = 0;                         ///< of the failed step
  std::string error;                         ///< its last line of output
  double build_seconds = 0.0, eval_seconds = 0.0;
  std::uint64_t peak_rss_bytes = 0;          ///< largest of its steps (wait4's ru_maxrss)
  nlohmann::json counts = nlohmann::json::object();   ///< frames, vertices, instances, nodes
  nlohmann::json metrics = nlohmann::json::object();  ///< headline figures per evaluation
  std::filesystem::path log;

  nlohmann::json toJson() const;
  static ScanRecord fromJson(const nlohmann::json& j);
};

/// The batch: every manifest scan's record and this run's totals.
struct BatchSummary {
  std::vector<ScanRecord> scans;  ///< manifest order
  std::size_t ok = 0, failed = 0, pending = 0;
  std::size_t built = 0, skipped = 0;  ///< this run
  double wall_seconds = 0.0;           ///< this run
  int jobs = 1;
  Shard shard;

  /// Every scan of the shard this run covered is ok.
  bool shardSucceeded() const;
  nlohmann::json toJson() const;
  /// One row per scan: scene, status, times, memory, counts, then every metric column.
  std::string csv() const;
  /// The closing lines `batch` prints: counts, where the summary went, and a warning when not
  /// every scan succeeded (`all`).
  std::string text(const std::filesystem::path& out, bool report_only, bool all) const;
};

/// The line `batch` prints as scan `done` of `total` finishes: built with its time, memory and
/// headline metrics, or failed with the step, exit code, error and log.
std::string scanRecordLine(const ScanRecord& record, std::size_t done, std::size_t total);

/// The config hash of a scan: FNV-1a over the program version, the scan and ground-truth
/// paths, the build arguments, the contents of the build config they name and the
/// evaluations. Outputs complete for the same hash are not rebuilt.
std::string scanConfigHash(const BatchScan& scan, std::span<const std::string> build_arguments,
                           const BatchOptions& options);

/// `build` arguments of one scan (program name and --out left out): the manifest's options,
/// the batch's, the scan's, in rising priority. An inline config object is written to
/// `inline_config_file` and passed by that name.
std::vector<std::string> scanBuildArguments(const BatchScan& scan, const nlohmann::json& manifest_options,
                                            const BatchOptions& options,
                                            const std::filesystem::path& inline_config_file);

/// Called as each scan of the run finishes (built, skipped or failed).
using BatchProgress = std::function<void(const ScanRecord& record, std::size_t done, std::size_t total)>;

/// Runs the shard's scans that are not complete, `jobs` at a time, each step (build, then each
/// evaluation) as a child process of `options.program` with its output in DIR/logs/<name>.log;
/// a failed scan is recorded and the others go on. Writes DIR/logs/<name>.json per scan as it
/// finishes and DIR/summary.json + summary.csv at the end (every manifest scan, from the
/// records). Children die with the batch (PR_SET_PDEATHSIG). Throws InputError for bad options.
BatchSummary runBatch(const BatchManifest& manifest, const BatchOptions& options,
                      const BatchProgress& progress = {});

/// A folder of scene outputs (a batch's DIR, or any folder whose subfolders hold a build's
/// report.json): each scene's name, output folder, scan and ground truth (from the batch
/// record when there is one, else from report.json's dataset path). Sorted by name.
struct SceneOutput {
  std::string name;
  std::filesystem::path output, scan, gt;
};
std::vector<SceneOutput> sceneOutputs(const std::filesystem::path& dir);
/// True when `dir` holds scene outputs (a subfolder with report.json).
bool isSceneOutputsFolder(const std::filesystem::path& dir);

/// The ground truth of `scene` for evaluation: with `gt` empty, the scene's own; `gt` a batch
/// manifest (.txt/.json), the entry of that name (its gt, else its path); `gt` a folder with a
/// subfolder of that name, the subfolder; else `gt` itself (a multi-scene ground-truth folder,
/// read with the scene's name). Throws InputError when none is known.
struct GroundTruthLocation {
  std::filesystem::path path;
  std::string scene;  ///< the scene to read from a multi-scene folder; empty for a scan folder
};
GroundTruthLocation sceneGroundTruth(const SceneOutput& scene, const std::filesystem::path& gt);

}  // namespace og
