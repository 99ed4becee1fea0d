// octree-graph batch: build (and evaluate) many scans, resumable, in shards (docs/batch.md).
#include <algorithm>

#include "command.hpp"
#include "og/core/resources.hpp"
#include "og/pipeline/batch.hpp"

namespace og::cli {
namespace {

struct BatchArgs {
  std::vector<std::string> sources;
  std::string shard;
  BatchOptions options;
};

int runBatchCommand(const BatchArgs& a, bool quiet) {
  const BatchManifest manifest = readBatchManifest(a.sources);
  BatchOptions o = a.options;
  o.program = runningProgram();
  o.program_version = OG_VERSION;
  if (o.eval == std::vector<std::string>{"all"}) o.eval = batchEvalKinds();
  if (!a.shard.empty()) o.shard = parseShard(a.shard);
  else if (const auto s = shardFromSlurm()) o.shard = *s;
  if (!quiet) std::cout << batchStartLine(manifest, o) << std::flush;
  const BatchSummary summary = runBatch(manifest, o, [&](const ScanRecord& r, std::size_t done, std::size_t total) {
    if (!quiet) std::cout << scanRecordLine(r, done, total) << std::flush;
  });
  const bool all = o.report_only ? summary.failed == 0 && summary.pending == 0 : summary.shardSucceeded();
  if (!quiet) std::cout << summary.text(o.out, o.report_only, all);
  return all ? 0 : 1;
}

std::function<int()> setupBatch(CLI::App& app, GlobalOptions& global) {
  auto a = std::make_shared<BatchArgs>();
  app.add_option("scans", a->sources,
                 "Scan lists: a text file (one 'PATH [CONFIG.json]' per line), a JSON manifest "
                 "({\"scans\": [{\"path\", \"name\", \"gt\", build options}], \"options\"}), a "
                 "folder of scan folders, a scan folder or a glob pattern")->required();
  app.add_option("--out", a->options.out, "Batch folder: DIR/<scene>/ (build outputs), DIR/logs/, DIR/summary.*")
      ->required();
  app.add_option("--jobs,-j", a->options.jobs, "Scans built at once");
  app.add_option("--threads", a->options.threads_per_job,
                 "Threads per job (OMP_NUM_THREADS; 0 = cores / jobs; an OMP_NUM_THREADS in the environment wins)");
  app.add_option("--shard", a->shard,
                 "K/N: only the scans i with i mod N = K (default: the Slurm array task's, else 0/1)");
  app.add_option("--eval", a->options.eval,
                 "Evaluate each built scan against its ground truth: instance, agnostic, semantic, "
                 "retrieval, planning or all")->delimiter(',');
  app.add_flag("--force", a->options.force, "Rebuild scans that are already complete for the same config");
  app.add_flag("--report-only", a->options.report_only,
               "Run nothing: collect the scans' records into DIR/summary.json and .csv (exit 0 when every scan is ok)");
  nlohmann::json& build = a->options.build_options;
  for (const std::string& name : batchBuildOptionNames()) {
    std::string flag = "--" + name;
    std::replace(flag.begin(), flag.end(), '_', '-');
    const std::string help = "Passed to every scan's `build` (see build --help)";
    if (name == "stride") app.add_option_function<std::string>(flag, [&build](const std::string& v) { build["stride"] = batchStride(v); }, help);
    else app.add_option_function<std::string>(flag, [&build, name](const std::string& v) { build[name] = v; }, help);
  }
  app.footer(
      "Each scan runs `octree-graph build` (then the evaluations) as its own process with its log in "
      "DIR/logs/<scene>.log and its record in DIR/logs/<scene>.json. A scan whose outputs are complete for the same "
      "config hash is skipped, so a killed batch rerun finishes only the missing scans; a failed scan does not stop "
      "the others. Exit 0 when every scan of the shard succeeded, 1 otherwise, 2 for bad input. Dataset-level "
      "scores: `octree-graph eval instance --pred DIR` (and semantic, retrieval, planning). See docs/batch.md.");
  return [a, &global] { return runBatchCommand(*a, global.quiet); };
}

Registrar batch_command{{"batch", "Build (and evaluate) many scans: resumable, in shards, Slurm-ready",
                         15, setupBatch}};

}  // namespace
}  // namespace og::cli
