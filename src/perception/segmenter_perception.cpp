#include "og/perception/segmenter_perception.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <thread>
#include <vector>

#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/core/progress.hpp"
#include "og/io/atomic_output.hpp"
#include "og/io/dataset.hpp"
#include "og/io/image_io.hpp"

namespace fs = std::filesystem;

namespace og {
namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The segmenter's masks as detections without features (scores checked against masks).
FrameDetections toDetections(SegmentedMasks&& s, const std::string& segmenter) {
  if (s.scores.size() != s.masks.size())
    throw InputError(segmenter, fmt::format("segmenter gave {} scores for {} masks",
                                            s.scores.size(), s.masks.size()));
  FrameDetections d;
  d.masks = std::move(s.masks);
  d.scores = std::move(s.scores);
  return d;
}

/// CLIP features of the detections' masks (0 rows for no masks).
FeatureMatrix maskFeatures(const ClipImageEncoder& encoder, const Frame& frame,
                           const FrameDetections& d) {
  return d.masks.empty() ? FeatureMatrix(0, encoder.dim()) : encoder.encodeMasks(frame.color, d.masks);
}

std::string fileStem(const Frame& frame) {
  return frame.id.empty() ? std::to_string(frame.index) : frame.id;
}

}  // namespace

SegmenterRegistry& segmenters() {
  static SegmenterRegistry registry = [] {
    SegmenterRegistry r("segmenter");
    r.add({"builtin", 0, "builtin", [](const std::string&, const SegmenterOptions& o) {
             return std::unique_ptr<Segmenter>(std::make_unique<RgbdSegmenter>(o.builtin));
           }});
    r.add({"torchscript", ':', "torchscript:FILE", [](const std::string& argument, const SegmenterOptions& o) {
             const fs::path file = argument;
             if (!fs::is_regular_file(file)) throw InputError(file, "TorchScript mask model not found");
             return loadTorchScriptSegmenter(file, o.threads);
           }});
    return r;
  }();
  return registry;
}

bool isSegmenterSpec(const std::string& spec) {
  return segmenters().contains(spec) || spec.rfind("torchscript:", 0) == 0;
}

std::unique_ptr<Segmenter> makeSegmenter(const std::string& spec,
                                         const RgbdSegmenterConfig& builtin, int threads) {
  if (spec == "torchscript:") throw InputError("segmenter '" + spec + "': give torchscript:FILE");
  return segmenters().make(spec, SegmenterOptions{builtin, threads});
}

SegmenterPerception::SegmenterPerception(std::unique_ptr<Segmenter> segmenter,
                                         std::shared_ptr<const ClipImageEncoder> encoder)
    : segmenter_(std::move(segmenter)), encoder_(std::move(encoder)) {
  if (!segmenter_) throw InputError("SegmenterPerception needs a segmenter");
}

std::string SegmenterPerception::name() const {
  std::string n = "segmenter:" + segmenter_->name();
  if (encoder_) n += "+clip:" + encoder_->info().name;
  return n;
}

FrameDetections SegmenterPerception::detect(const Frame& frame) {
  FrameDetections d = toDetections(segmenter_->segment(frame), segmenter_->name());
  if (encoder_) d.features = maskFeatures(*encoder_, frame, d);
  return d;
}

std::optional<RegionFeatures> SegmenterPerception::extract(const Frame& frame,
                                                           const MaskImage& mask) {
  return std::move(extractBatch(frame, std::span<const MaskImage>(&mask, 1)).front());
}

std::vector<std::optional<RegionFeatures>> SegmenterPerception::extractBatch(
    const Frame& frame, std::span<const MaskImage> masks) {
  std::vector<std::optional<RegionFeatures>> out(masks.size());
  if (!encoder_) return out;
  std::vector<std::size_t> slot;  // the non-empty masks
  for (std::size_t k = 0; k < masks.size(); ++k) {
    const auto px = masks[k].pixels();
    if (std::any_of(px.begin(), px.end(), [](std::uint8_t p) { return p; })) slot.push_back(k);
  }
  if (slot.empty()) return out;
  // Empty masks are rare: copy the others only when there is one to leave out.
  std::vector<MaskImage> filled;
  if (slot.size() < masks.size())
    for (std::size_t k : slot) filled.push_back(masks[k]);
  const FeatureMatrix f = encoder_->encodeMasks(
      frame.color, slot.size() < masks.size() ? std::span<const MaskImage>(filled) : masks);
  for (std::size_t j = 0; j < slot.size(); ++j) {
    RegionFeatures r;
    r.visual.assign(f.row(j).begin(), f.row(j).end());
    out[slot[j]] = std::move(r);
  }
  return out;
}

PerceiveSummary writeSegmenterPerception(
    const Dataset& dataset, const std::function<std::unique_ptr<Segmenter>()>& make_segmenter,
    std::shared_ptr<const ClipImageEncoder> encoder, const fs::path& out,
    const PerceiveOptions& options, Progress* progress) {
  const std::size_t n = dataset.frameCount();
  if (n == 0) throw InputError(dataset.path(), "the dataset has no frames");
  const std::size_t workers =
      static_cast<std::size_t>(std::clamp<int>(options.workers, 1, 256));
  std::vector<std::unique_ptr<SegmenterPerception>> sources;
  for (std::size_t w = 0; w < std::min(workers, n); ++w)
    sources.push_back(std::make_unique<SegmenterPerception>(make_segmenter(), encoder));

  PerceiveSummary summary;
  summary.source = sources[0]->name();
  summary.dim = encoder ? encoder->dim() : 0;
  summary.min_masks = SIZE_MAX;
  AtomicDirectory dir(out);
  if (!options.overlays.empty()) fs::create_directories(options.overlays);
  nlohmann::json frames = nlohmann::json::array();
  if (progress) progress->begin("perceive", n);

  // Batches of `workers` frames: load and segment in parallel, encode and write in order.
  for (std::size_t first = 0; first < n; first += sources.size()) {
    const std::size_t count = std::min(sources.size(), n - first);
    std::vector<Frame> batch(count);
    std::vector<SegmentedMasks> segs(count);
    std::vector<std::exception_ptr> errors(count);
    auto t = std::chrono::steady_clock::now();
    auto work = [&](std::size_t k) {
      try {
        batch[k] = dataset.frame(first + k);
        segs[k] = sources[k]->segmenter().segment(batch[k]);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    };
    if (count == 1) {
      work(0);
    } else {
      std::vector<std::thread> threads;
      for (std::size_t k = 0; k < count; ++k) threads.emplace_back(work, k);
      for (auto& th : threads) th.join();
    }
    for (const auto& e : errors)
      if (e) std::rethrow_exception(e);
    summary.seconds_segment += since(t);

    for (std::size_t k = 0; k < count; ++k) {
      const Frame& frame = batch[k];
      FrameDetections d = toDetections(std::move(segs[k]), sources[k]->segmenter().name());
      t = std::chrono::steady_clock::now();
      if (encoder) d.features = maskFeatures(*encoder, frame, d);
      summary.seconds_encode += since(t);
      t = std::chrono::steady_clock::now();
      const std::string stem = fileStem(frame);
      writePerceptionFrame(dir.path() / (stem + ".npz"), d, options.write);
      if (!options.overlays.empty() && !frame.color.empty())
        writePng(options.overlays / (stem + ".png"), overlayMasks(frame.color, d.masks, 0.45));
      summary.seconds_write += since(t);
      ++summary.frames;
      summary.masks += d.size();
      summary.min_masks = std::min(summary.min_masks, d.size());
      summary.max_masks = std::max(summary.max_masks, d.size());
      frames.push_back({{"id", stem}, {"masks", d.size()}});
      if (progress) progress->advance();
    }
  }
  if (progress) progress->finish();

  nlohmann::json info{{"source", summary.source},
                      {"format_version", 1},
                      {"segmenter", sources[0]->segmenter().name()},
                      {"clip", encoder ? nlohmann::json(encoder->info().name) : nlohmann::json()},
                      {"dim", summary.dim},
                      {"frames", summary.frames},
                      {"detections", summary.masks},
                      {"metadata", options.metadata},
                      {"per_frame", frames}};
  writeFileAtomic(dir.path() / "perception.json",
                  [&](std::ostream& o) { o << info.dump(2) << "\n"; });
  dir.commit();
  return summary;
}

}  // namespace og

namespace og {

PerceiveSummary perceiveDataset(const PerceiveRequest& r, Progress* progress) {
  namespace fs = std::filesystem;
  if (r.stride < 1) throw InputError("--stride must be >= 1");
  if (r.threads < 0) throw InputError("--threads must be >= 0 (0 = all cores)");
  if ((r.width == 0) != (r.height == 0) || r.width < 0 || r.height < 0)
    throw InputError("--width and --height must be given together and be positive");
  if (!isSegmenterSpec(r.segmenter))
    throw InputError("unknown segmenter '" + r.segmenter + "' (use builtin or torchscript:FILE)");
  if (!fs::is_directory(r.dataset)) throw InputError(r.dataset, "dataset folder not found");
  const bool builtin = r.segmenter == "builtin";
  if (!r.segmenter_config.empty() && !builtin)
    throw InputError("--segmenter-config applies to --segmenter builtin only");
  RgbdSegmenterConfig seg_config;
  if (!r.segmenter_config.empty())
    seg_config = loadConfig<RgbdSegmenterConfig>(loadJsonFile(r.segmenter_config), r.segmenter_config.string());
  const int threads = r.threads == 0 ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) : r.threads;

  DatasetOptions dopt;
  dopt.stride = r.stride;
  dopt.width = r.width;
  dopt.height = r.height;
  const std::unique_ptr<Dataset> dataset = openDataset(r.dataset, dopt);
  if (dataset->frameCount() == 0) throw InputError(r.dataset, "the dataset has no frames");

  std::shared_ptr<const ClipImageEncoder> encoder;
  if (!r.clip.empty()) {
    loadClipModelInfo(r.clip);  // names a missing folder or clip.json, with or without libtorch
    ClipRuntimeConfig clip_config;
    clip_config.threads = threads;
    encoder = std::make_shared<ClipImageEncoder>(r.clip, clip_config);
  }
  PerceiveOptions options;
  options.workers = builtin ? threads : 1;
  options.write.packed_masks = !r.unpacked;
  options.write.float16 = !r.float32;
  options.overlays = r.overlays;
  const auto absolute = [](const fs::path& p) { return fs::absolute(p).lexically_normal().string(); };
  options.metadata = {{"dataset", absolute(r.dataset)},
                      {"stride", r.stride},
                      {"segmenter_spec", r.segmenter},
                      {"clip_model_dir", r.clip.empty() ? nlohmann::json() : nlohmann::json(absolute(r.clip))}};
  if (builtin) options.metadata["segmenter_config"] = toJson(seg_config);
  PerceiveSummary s = writeSegmenterPerception(
      *dataset, [&] { return makeSegmenter(r.segmenter, seg_config, threads); }, encoder, r.out, options, progress);
  if (encoder) s.encoder = encoder->info().name;
  return s;
}

std::string describePerceive(const PerceiveRequest& r, const PerceiveSummary& s) {
  return fmt::format(
      "perceive: {} frames (stride {}), {} masks ({:.1f} per frame, {}..{}), {}\n"
      "segment {:.2f} s, encode {:.2f} s, write {:.2f} s\nwrote {}{}\n",
      s.frames, r.stride, s.masks, static_cast<double>(s.masks) / double(s.frames), s.min_masks, s.max_masks,
      s.encoder.empty() ? std::string("no features (give --clip MODEL_DIR for CLIP features)")
                        : fmt::format("{}-d CLIP features ({})", s.dim, s.encoder),
      s.seconds_segment, s.seconds_encode, s.seconds_write, r.out.string(),
      r.overlays.empty() ? std::string() : ", overlays in " + r.overlays.string());
}

}  // namespace og
