#pragma once
// What `synth` and `render-cloud` share: their output options and the end of a scan (oracle
// perception, summary report, commit, printout).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "command.hpp"
#include "og/io/atomic_output.hpp"
#include "og/io/dataset.hpp"
#include "og/perception/text_encoder.hpp"
#include "og/synth/synth_scan.hpp"

namespace og {
class Progress;
}

namespace og::cli {

struct ScanOutputOptions {
  std::string out, config_file, encoder = "auto", data_dir = defaultDataDir(), report;
  std::optional<std::uint64_t> seed;
  std::optional<int> frames;
  bool noise = false, no_perception = false;
};

/// Adds --out, --frames, --seed, --noise, --config, --no-perception, --encoder, --data, --report.
void addScanOutputOptions(CLI::App& app, ScanOutputOptions& o, const std::string& seed_help,
                          const std::string& config_help);

/// The oracle's text encoder (null with --no-perception); made before the scan so a bad
/// --encoder fails at once.
std::unique_ptr<TextEncoder> scanEncoder(const ScanOutputOptions& o);

/// Runs the oracle into dir (when encoder is set), writes --report, commits dir and prints the
/// summary. `seed` seeds the oracle.
int finishScan(ScanSummary summary, AtomicDirectory& dir, const ScanOutputOptions& o,
               const TextEncoder* encoder, std::uint64_t seed, Progress& progress,
               const GlobalOptions& global);

}  // namespace og::cli
