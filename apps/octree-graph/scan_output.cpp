#include "scan_output.hpp"

#include <fmt/format.h>

#include <chrono>
#include <iostream>

#include "og/core/error.hpp"
#include "og/core/progress.hpp"
#include "og/perception/default_text_encoder.hpp"
#include "og/perception/oracle.hpp"

namespace fs = std::filesystem;

namespace og::cli {

void addScanOutputOptions(CLI::App& app, ScanOutputOptions& o, const std::string& seed_help,
                          const std::string& config_help) {
  app.add_option("--out", o.out, "Output scan folder (replaced when it exists); its name is the scene name")
      ->required();
  app.add_option("--seed", o.seed, seed_help);
  app.add_option("--frames", o.frames, "Number of frames, spread evenly over the path (0 = all)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--noise", o.noise, "Simulate depth sensor noise (axial noise, quantisation, drop-outs)");
  app.add_option("--config", o.config_file, config_help)->check(CLI::ExistingFile);
  app.add_flag("--no-perception", o.no_perception, "Do not run the oracle perception");
  app.add_option("--encoder", o.encoder, "Text encoder of the oracle: auto, table, hash")->capture_default_str();
  app.add_option("--data", o.data_dir, "Shared data folder with clip/ and scannet-meta/ ($OG_DATA_DIR)")
      ->capture_default_str();
  app.add_option("--report", o.report, "Write the summary as JSON to this file");
}

std::unique_ptr<TextEncoder> scanEncoder(const ScanOutputOptions& o) {
  if (o.no_perception) return nullptr;
  return makeTextEncoder(parseTextEncoderKind(o.encoder), o.data_dir);
}

int finishScan(ScanSummary s, AtomicDirectory& dir, const ScanOutputOptions& o,
               const TextEncoder* encoder, std::uint64_t seed, Progress& progress,
               const GlobalOptions& global) {
  std::string perception = "not written (--no-perception)";
  if (encoder) {
    const auto t = std::chrono::steady_clock::now();
    OracleConfig oc;
    oc.seed = seed;
    const OracleSummary os = writeOraclePerception(dir.path(), oc, *encoder, &progress);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    s.stage_seconds["perception"] = sec;
    s.seconds += sec;
    perception = fmt::format("{} frames, {} oracle detections, text encoder {} ({})", os.frames,
                             os.detections, os.encoder,
                             textEncoderReason(parseTextEncoderKind(o.encoder), o.data_dir));
  }
  if (!o.report.empty()) {
    const auto j = s.toJson();
    writeFileAtomic(o.report, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
  }
  dir.commit();
  if (!global.quiet) std::cout << s.text() << "perception: " << perception << "\nwrote " << o.out << "\n";
  return 0;
}

}  // namespace og::cli
