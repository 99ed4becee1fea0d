#pragma once
// Live perception from a class-agnostic segmenter and an optional CLIP image encoder, and
// writing it as perception .npz files (`octree-graph perceive`).
#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "og/core/registry.hpp"
#include "og/perception/clip_model.hpp"
#include "og/perception/perception_format.hpp"
#include "og/perception/perception_source.hpp"
#include "og/perception/rgbd_segmenter.hpp"
#include "og/perception/segmenter.hpp"

namespace og {

class Dataset;
class Progress;

/// What a segmenter is made with.
struct SegmenterOptions {
  RgbdSegmenterConfig builtin;  ///< settings of "builtin"
  int threads = 0;              ///< TorchScript threads (0 = all cores)
};

/// Mask sources by the spec a command line names them with: "builtin" (RgbdSegmenter) and
/// "torchscript:FILE" (loadTorchScriptSegmenter). A program adds its own segmenter here to make
/// `build --perception NAME` and `perceive --segmenter NAME` run it.
using SegmenterRegistry = Registry<std::unique_ptr<Segmenter>, const SegmenterOptions&>;
SegmenterRegistry& segmenters();

/// segmenters().make(spec, {builtin, threads}). InputError for another spec, a missing file, or
/// a TorchScript model when built without libtorch.
std::unique_ptr<Segmenter> makeSegmenter(const std::string& spec,
                                         const RgbdSegmenterConfig& builtin = {},
                                         int threads = 0);

/// True when `spec` names a segmenter (what makeSegmenter accepts), without loading it.
bool isSegmenterSpec(const std::string& spec);

/// Masks and scores from a Segmenter; visual features of the masks from a CLIP image encoder
/// when one is given (else features are empty and extract() cannot re-extract).
class SegmenterPerception final : public PerceptionSource {
 public:
  explicit SegmenterPerception(std::unique_ptr<Segmenter> segmenter,
                               std::shared_ptr<const ClipImageEncoder> encoder = nullptr);
  /// "segmenter:<segmenter name>" plus "+clip:<model name>" with an encoder.
  std::string name() const override;
  /// Masks (highest score first is not implied: the segmenter's order), scores, and features
  /// (M × D rows, or an empty 0 × 0 matrix without an encoder).
  FrameDetections detect(const Frame& frame) override;
  bool canExtract() const override { return encoder_ != nullptr; }
  /// The encoder's feature of the mask (IFA views); nullopt without an encoder or for an
  /// empty mask.
  std::optional<RegionFeatures> extract(const Frame& frame, const MaskImage& mask) override;
  /// The non-empty masks encoded in one encoder call.
  std::vector<std::optional<RegionFeatures>> extractBatch(const Frame& frame,
                                                          std::span<const MaskImage> masks) override;

  Segmenter& segmenter() noexcept { return *segmenter_; }
  const ClipImageEncoder* encoder() const noexcept { return encoder_.get(); }

 private:
  std::unique_ptr<Segmenter> segmenter_;
  std::shared_ptr<const ClipImageEncoder> encoder_;
};

/// How writeSegmenterPerception runs.
struct PerceiveOptions {
  /// Segmenters run on this many frames at once, each worker with its own segmenter from the
  /// factory (1 for models that use threads themselves). Encoding is sequential.
  int workers = 1;
  PerceptionWriteOptions write{.packed_masks = true, .float16 = true, .compress = true};
  /// When set, also writes <overlays>/<frame id>.png: the masks over the colour image.
  std::filesystem::path overlays;
  /// Recorded in perception.json (e.g. the segmenter config).
  nlohmann::json metadata = nlohmann::json::object();
};

/// What writeSegmenterPerception wrote.
struct PerceiveSummary {
  std::size_t frames = 0, masks = 0;
  std::size_t min_masks = 0, max_masks = 0;
  std::size_t dim = 0;  ///< feature dimension (0 without an encoder)
  std::string source;   ///< the SegmenterPerception name
  std::string encoder;  ///< the CLIP model's name (empty without one)
  double seconds_segment = 0, seconds_encode = 0, seconds_write = 0;
};

/// Segments (and encodes) every frame of `dataset` and writes <out>/<frame id>.npz (frame index
/// when the id is empty) plus <out>/perception.json, the folder appearing whole on success (an
/// existing one is replaced; nothing is left on error).
PerceiveSummary writeSegmenterPerception(
    const Dataset& dataset, const std::function<std::unique_ptr<Segmenter>()>& make_segmenter,
    std::shared_ptr<const ClipImageEncoder> encoder, const std::filesystem::path& out,
    const PerceiveOptions& options = {}, Progress* progress = nullptr);

/// `octree-graph perceive` (the options of the same names).
struct PerceiveRequest {
  std::filesystem::path dataset;  ///< a scan folder in any layout openDataset reads
  std::string segmenter = "builtin";     ///< a segmenters() spec
  std::filesystem::path segmenter_config;  ///< JSON RgbdSegmenterConfig (builtin only)
  std::filesystem::path clip;  ///< CLIP model folder: a visual feature per mask; empty = none
  int stride = 1;
  int threads = 0;             ///< frames segmented at once (builtin) and model threads; 0 = all cores
  int width = 0, height = 0;   ///< read frames at this size; 0 = their own
  std::filesystem::path overlays;
  bool float32 = false, unpacked = false;
  std::filesystem::path out;
};

/// Checks the request (InputError naming the option or file), opens the dataset, makes the
/// segmenter and encoder and runs writeSegmenterPerception, recording the request in
/// perception.json.
PerceiveSummary perceiveDataset(const PerceiveRequest& request, Progress* progress = nullptr);
/// The summary line `perceive` prints.
std::string describePerceive(const PerceiveRequest& request, const PerceiveSummary& summary);

}  // namespace og
