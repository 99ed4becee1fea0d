// octree-graph oracle SCAN: simulated perception for a labelled scan.
// octree-graph perception-info PATH: check and summarise perception .npz files.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <optional>

#include "command.hpp"
#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/core/progress.hpp"
#include "og/perception/default_text_encoder.hpp"
#include "og/perception/oracle.hpp"
#include "og/perception/perception_format.hpp"
#include "og/perception/perception_summary.hpp"

namespace fs = std::filesystem;

namespace og::cli {
namespace {

struct OracleOptions {
  std::string scan, config_file, encoder = "auto", data_dir = defaultDataDir();
  std::optional<std::uint64_t> seed;
  bool float32 = false, unpacked = false;
};

int runOracle(const OracleOptions& o, const GlobalOptions& global) {
  OracleConfig config = configFromFile<OracleConfig>(o.config_file);
  if (o.seed) config.seed = *o.seed;
  const auto encoder = makeTextEncoder(parseTextEncoderKind(o.encoder), o.data_dir);
  Progress progress(Progress::Options{.quiet = global.quiet});
  const PerceptionWriteOptions write{.packed_masks = !o.unpacked, .float16 = !o.float32};
  const OracleSummary s = writeOraclePerception(o.scan, config, *encoder, &progress, write);
  if (!global.quiet)
    std::cout << fmt::format("oracle perception: {} frames, {} detections ({:.1f} per frame), "
                             "text encoder {} ({}-d; {}), seed {}\nwrote {}\n",
                             s.frames, s.detections,
                             s.frames ? static_cast<double>(s.detections) / s.frames : 0.0,
                             s.encoder, encoder->dim(),
                             textEncoderReason(parseTextEncoderKind(o.encoder), o.data_dir), config.seed,
                             (fs::path(o.scan) / "perception").string());
  return 0;
}

Command oracleCommand() {
  return {"oracle",
          "Simulate perception (masks, features, captions) for a labelled scan from its "
          "instance images",
          40, [](CLI::App& app, const GlobalOptions& global) {
            auto o = std::make_shared<OracleOptions>();
            app.footer(
                "Writes SCAN/perception/<id>.npz for every SCAN/instance/<id>.png (the perception "
                "format of docs/perception-format.md) and SCAN/perception/oracle.json. Masks come "
                "from the ground-truth instance images with a seeded error model (misses, "
                "splits, merges, boundary noise, spurious masks); features are text embeddings "
                "of the classes in SCAN/gt/objects.json plus noise. An existing perception "
                "folder is replaced.");
            app.add_option("scan", o->scan, "Scan folder with instance/ and gt/objects.json")
                ->required()
                ->check(CLI::ExistingDirectory);
            app.add_option("--config", o->config_file,
                           "JSON file with OracleConfig fields (error rates, noise levels)")
                ->check(CLI::ExistingFile);
            app.add_option("--seed", o->seed, "Random seed (overrides the config's)");
            app.add_option("--encoder", o->encoder,
                           "Text encoder for class features: auto (the CLIP table when --data has "
                           "it, else hash), table, hash")
                ->capture_default_str();
            app.add_option("--data", o->data_dir,
                           "Shared data folder holding clip/ and scannet-meta/ ($OG_DATA_DIR)")
                ->capture_default_str();
            app.add_flag("--float32", o->float32, "Store features as float32 (default float16)");
            app.add_flag("--unpacked", o->unpacked,
                         "Store masks as bool arrays (default np.packbits bits)");
            return [o, &global] { return runOracle(*o, global); };
          }};
}

struct InfoOptions {
  std::string path;
  int width = 0, height = 0;
};

int runInfo(const InfoOptions& o) {
  std::cout << summarizePerceptionFiles(o.path, o.width, o.height).text();
  return 0;
}

Command infoCommand() {
  return {"perception-info", "Check perception .npz files and summarise them", 41,
          [](CLI::App& app, const GlobalOptions&) {
            auto o = std::make_shared<InfoOptions>();
            app.footer(
                "Reads every <frame id>.npz of a folder (or one file) with the same checks the "
                "pipeline applies (docs/perception-format.md) and prints counts, sizes and "
                "dimensions. Exit code 2 names the first bad file and member.");
            app.add_option("path", o->path, "A perception folder or one .npz file")->required();
            app.add_option("--width", o->width, "Expected mask width (0 = any)");
            app.add_option("--height", o->height, "Expected mask height (0 = any)");
            return [o] { return runInfo(*o); };
          }};
}

const Registrar oracle_reg{oracleCommand()};
const Registrar info_reg{infoCommand()};

}  // namespace
}  // namespace og::cli
