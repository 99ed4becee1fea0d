// octree-graph batch: build (and evaluate) many scans, resumable, in shards (docs/batch.md).
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>

#include "command.hpp"
#include "og/core/error.hpp"
#include "og/pipeline/batch.hpp"

namespace fs = std::filesystem;

namespace og::cli {
namespace {

struct BatchArgs {
  std::vector<std::string> sources, eval;
  std::string out, shard;
  std::optional<int> stride;
  std::map<std::string, std::string> build;  ///< build option name → value
  int jobs = 1, threads = 0;
  bool force = false, report_only = false;
};

fs::path selfPath() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw InputError("batch: cannot find its own program (/proc/self/exe)");
  return p;
}

int runBatchCommand(const BatchArgs& a, bool quiet) {
  const BatchManifest manifest = readBatchManifest(a.sources);
  BatchOptions o;
  o.program = selfPath();
  o.program_version = OG_VERSION;
  o.out = a.out;
  for (const auto& [k, v] : a.build)
    if (!v.empty()) o.build_options[k] = v;
  if (a.stride) o.build_options["stride"] = *a.stride;
  o.eval = a.eval;
  if (o.eval == std::vector<std::string>{"all"}) o.eval = batchEvalKinds();
  o.jobs = a.jobs;
  o.threads_per_job = a.threads;
  o.force = a.force;
  o.report_only = a.report_only;
  if (!a.shard.empty()) o.shard = parseShard(a.shard);
  else if (const auto s = shardFromSlurm()) o.shard = *s;

  std::size_t in_shard = 0;
  for (std::size_t i = 0; i < manifest.scans.size(); ++i) in_shard += o.shard.contains(i);
  if (!quiet)
    std::cout << fmt::format("batch: {} scans, shard {}/{} ({} scans){}, {} job(s) at a time\n",
                             manifest.scans.size(), o.shard.index, o.shard.count, in_shard,
                             o.report_only ? ", report only" : "", o.jobs)
              << std::flush;
  const BatchSummary summary = runBatch(manifest, o, [&](const ScanRecord& r, std::size_t done, std::size_t total) {
    if (!quiet) std::cout << scanRecordLine(r, done, total) << std::flush;
  });
  const bool all = o.report_only ? summary.failed == 0 && summary.pending == 0 : summary.shardSucceeded();
  if (!quiet) std::cout << summary.text(a.out, o.report_only, all);
  return all ? 0 : 1;
}

Registrar batch_command{
    {"batch", "Build (and evaluate) many scans: resumable, in shards, Slurm-ready", 15,
     [](CLI::App& app, const GlobalOptions& global) {
       auto a = std::make_shared<BatchArgs>();
       app.add_option("scans", a->sources,
                      "Scan lists: a text file (one 'PATH [CONFIG.json]' per line), a JSON manifest "
                      "({\"scans\": [{\"path\", \"name\", \"gt\", build options}], \"options\"}), a "
                      "folder of scan folders, a scan folder or a glob pattern")
           ->required();
       app.add_option("--out", a->out, "Batch folder: DIR/<scene>/ (build outputs), DIR/logs/, DIR/summary.*")
           ->required();
       app.add_option("--jobs,-j", a->jobs, "Scans built at once")->capture_default_str();
       app.add_option("--threads", a->threads,
                      "Threads per job (OMP_NUM_THREADS; 0 = cores / jobs; an OMP_NUM_THREADS in the "
                      "environment wins)")
           ->capture_default_str();
       app.add_option("--shard", a->shard,
                      "K/N: only the scans i with i mod N = K (default: the Slurm array task's, else 0/1)");
       app.add_option("--eval", a->eval,
                      "Evaluate each built scan against its ground truth: instance, agnostic, semantic, "
                      "retrieval, planning or all")
           ->delimiter(',');
       app.add_flag("--force", a->force, "Rebuild scans that are already complete for the same config");
       app.add_flag("--report-only", a->report_only,
                    "Run nothing: collect the scans' records into DIR/summary.json and .csv (exit 0 "
                    "when every scan is ok)");
       for (const std::string& name : batchBuildOptionNames()) {
         if (name == "stride") continue;
         std::string flag = "--" + name;
         std::replace(flag.begin(), flag.end(), '_', '-');
         app.add_option(flag, a->build[name], "Passed to every scan's `build` (see build --help)");
       }
       app.add_option("--stride", a->stride, "Passed to every scan's `build`");
       app.footer(
           "Each scan runs `octree-graph build` (then the evaluations) as its own process with its "
           "log in DIR/logs/<scene>.log and its record in DIR/logs/<scene>.json. A scan whose outputs "
           "are complete for the same config hash is skipped, so a killed batch rerun finishes only "
           "the missing scans; a failed scan does not stop the others. Exit 0 when every scan of the "
           "shard succeeded, 1 otherwise, 2 for bad input. Dataset-level scores: `octree-graph eval "
           "instance --pred DIR` (and semantic, retrieval, planning). See docs/batch.md.");
       return [a, &global] { return runBatchCommand(*a, global.quiet); };
     }}};

}  // namespace
}  // namespace og::cli
