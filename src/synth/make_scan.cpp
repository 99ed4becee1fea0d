#include "og/synth/make_scan.hpp"

#include <fmt/format.h>

#include <chrono>
#include <memory>

#include "og/core/progress.hpp"
#include "og/io/atomic_output.hpp"
#include "og/io/dataset.hpp"
#include "og/perception/default_text_encoder.hpp"
#include "og/perception/oracle.hpp"

namespace og {
namespace {

/// Writes the scan with `write(folder, scene)` into a temporary folder, then the oracle
/// perception and the report, and commits the folder.
template <class Write>
std::string makeScan(const ScanOutput& o, std::uint64_t oracle_seed, Progress* progress, Write write) {
  // Made before the scan, so a bad encoder or data folder fails at once.
  const auto encoder = o.perception ? makeTextEncoder(o.encoder, o.data_dir) : nullptr;
  AtomicDirectory dir(o.out);
  ScanSummary s = write(dir.path(), sceneNameOf(o.out));
  std::string perception = "not written (--no-perception)";
  if (encoder) {
    const auto t = std::chrono::steady_clock::now();
    OracleConfig oc;
    oc.seed = oracle_seed;
    const OracleSummary os = writeOraclePerception(dir.path(), oc, *encoder, progress);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    s.stage_seconds["perception"] = sec;
    s.seconds += sec;
    perception = fmt::format("{} frames, {} oracle detections, text encoder {} ({})", os.frames,
                             os.detections, os.encoder, textEncoderReason(o.encoder, o.data_dir));
  }
  if (!o.report.empty()) {
    const auto j = s.toJson();
    writeFileAtomic(o.report, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
  }
  dir.commit();
  return s.text() + "perception: " + perception + "\nwrote " + o.out.string() + "\n";
}

}  // namespace

std::string makeSynthScan(const SynthScanConfig& config, const ScanOutput& output, Progress* progress) {
  return makeScan(output, config.scene.seed, progress, [&](const auto& folder, const std::string& scene) {
    return writeSynthScan(config, folder, scene, progress);
  });
}

std::string makeCloudScan(const std::filesystem::path& cloud_file, const CloudScanConfig& config,
                          const ScanOutput& output, Progress* progress) {
  const LabelledCloud cloud = readLabelledCloud(cloud_file);
  return makeScan(output, config.seed, progress, [&](const auto& folder, const std::string& scene) {
    return writeCloudScan(cloud, config, folder, scene, progress);
  });
}

}  // namespace og
