#pragma once
// `synth` and `render-cloud` whole: a scan written into its folder atomically, with the oracle
// perception and a JSON report beside it, and the summary the commands print.
#include <filesystem>
#include <string>

#include "og/perception/default_text_encoder.hpp"
#include "og/synth/synth_scan.hpp"

namespace og {

class Progress;

/// Where a scan goes and what comes with it.
struct ScanOutput {
  /// The scan folder: replaced whole on success, untouched on error; its name is the scene name.
  std::filesystem::path out;
  bool perception = true;         ///< run the oracle perception into OUT/perception
  TextEncoderKind encoder = TextEncoderKind::Auto;  ///< the oracle's text encoder
  std::filesystem::path data_dir;  ///< shared data folder (the CLIP table)
  std::filesystem::path report;    ///< also write the ScanSummary as JSON here; empty = none
};

/// writeSynthScan into `output.out`, the oracle seeded with the scene seed. Returns the summary
/// lines (ScanSummary::text, the perception, the folder written). InputError for a bad encoder,
/// before anything is rendered.
std::string makeSynthScan(const SynthScanConfig& config, const ScanOutput& output,
                          Progress* progress = nullptr);

/// writeCloudScan of the labelled cloud in `cloud` (readLabelledCloud), as makeSynthScan.
std::string makeCloudScan(const std::filesystem::path& cloud, const CloudScanConfig& config,
                          const ScanOutput& output, Progress* progress = nullptr);

}  // namespace og
