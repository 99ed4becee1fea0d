#pragma once
// Choosing where a build's masks and features come from by name: a folder of .npz files, the
// oracle of a synthetic scan, a live segmenter, or a source a program registers.
#include <filesystem>
#include <memory>
#include <string>

#include "og/core/registry.hpp"
#include "og/perception/oracle.hpp"
#include "og/perception/perception_source.hpp"
#include "og/perception/segmenter_perception.hpp"

namespace og {

/// What a perception source may be made with.
struct PerceptionContext {
  std::filesystem::path dataset;         ///< the scan (the oracle reads its ground truth)
  const TextEncoder* encoder = nullptr;  ///< the vocabulary's encoder (the oracle's features)
  OracleConfig oracle;                   ///< the oracle's error model
  SegmenterOptions segmenter;            ///< settings of live segmenters
  std::shared_ptr<const ClipImageEncoder> clip_image;  ///< features of live masks (may be null)
};

/// Live perception sources by name: "oracle" (OraclePerception::fromScan) and "folder:DIR"
/// (PerceptionDirectory). A program adds its own here to make `--perception NAME` run it.
using PerceptionRegistry = Registry<std::unique_ptr<PerceptionSource>, const PerceptionContext&>;
PerceptionRegistry& perceptionSources();

/// The source `spec` names: a registered one, a segmenter spec (SegmenterPerception over
/// segmenters() with ctx.clip_image), else the folder of that path. InputError when the folder
/// does not exist or the source cannot be made.
std::unique_ptr<PerceptionSource> makePerceptionSource(const std::string& spec,
                                                       const PerceptionContext& context);

}  // namespace og
