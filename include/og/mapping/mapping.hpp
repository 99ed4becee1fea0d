#pragma once
// The mapping stage end to end: frames + scene cloud + perception → InstanceMap.
//
//   og::DatasetFrames frames(*dataset);
//   og::MappingReport report;
//   og::InstanceMap map = og::buildInstanceMap(frames, dataset->sceneCloud(), perception,
//                                              og::presets::scannet(), &progress, &report);
//   og::labelInstances(map, og::Vocabulary::fromEncoder(names, encoder), config.labels);
#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "og/core/frame.hpp"
#include "og/core/point_cloud.hpp"
#include "og/io/dataset.hpp"
#include "og/mapping/cgsm.hpp"
#include "og/mapping/instance.hpp"
#include "og/mapping/instance_map.hpp"
#include "og/mapping/lifting.hpp"
#include "og/mapping/mapping_config.hpp"
#include "og/mapping/surface_merge.hpp"
#include "og/mapping/visibility_store.hpp"
#include "og/perception/perception_source.hpp"

namespace og {

class Progress;

/// The frames of a scan by strided index: what the mapping stage reads.
class FrameSequence {
 public:
  virtual ~FrameSequence() = default;
  virtual std::size_t frameCount() const = 0;
  /// Frame i (0 ≤ i < frameCount()); its index field is i.
  virtual Frame frame(std::size_t i) const = 0;
  /// Frame i with only the images `parts` asks for decoded.
  virtual Frame frame(std::size_t i, FrameParts parts) const { return keepParts(frame(i), parts); }
  /// True when frame() may be called from several threads at once (frames are then read
  /// ahead in parallel; otherwise one at a time, in order).
  virtual bool concurrentReads() const { return false; }
};

/// A Dataset as a FrameSequence (the dataset must outlive it).
class DatasetFrames final : public FrameSequence {
 public:
  explicit DatasetFrames(const Dataset& dataset) : dataset_(dataset) {}
  std::size_t frameCount() const override { return dataset_.frameCount(); }
  Frame frame(std::size_t i) const override { return dataset_.frame(i); }
  Frame frame(std::size_t i, FrameParts parts) const override { return dataset_.frame(i, parts); }
  bool concurrentReads() const override { return true; }

 private:
  const Dataset& dataset_;
};

/// One detection that became a segment, kept for IFA when features cannot be re-extracted.
struct DetectionRecord {
  std::uint32_t frame = 0;  ///< strided frame index
  std::uint32_t mask = 0;   ///< index in the frame's detections
  std::vector<float> feature;          ///< unit (empty when the source gives none)
  std::string caption;
  std::vector<float> caption_feature;  ///< unit (empty when none)
};

/// Timings and counts of one mapping run (for the JSON report).
struct MappingReport {
  struct Seconds {
    double index = 0;   ///< scene neighbour graph for DBSCAN
    double load = 0;    ///< frames and detections (lifting pass; summed over threads)
    double lift = 0;    ///< projection, masks, segment DBSCAN (summed over threads)
    double merge = 0;   ///< light and heavy merges (in order, one thread at a time)
    double lift_merge = 0;  ///< wall time of read + lift + merge, which overlap
    double post = 0;    ///< end-of-scan post-processing
    double ifa_load = 0;      ///< frames read again for IFA (summed over threads)
    double ifa_views = 0;     ///< re-projection, hulls (summed over threads), view ranking
    double ifa_features = 0;  ///< masks, re-extraction, aggregation
    double total = 0;
  } seconds;
  std::size_t vertices = 0;
  std::size_t frames = 0;                 ///< strided frames in the scan
  std::size_t frames_bad_pose = 0;        ///< skipped: non-finite pose
  std::size_t frames_without_masks = 0;   ///< skipped: no mask passed the score/border filters
  std::size_t frames_without_segments = 0;
  std::size_t visibility_frames = 0;  ///< frames whose visibility IFA reused
  std::size_t visibility_bytes = 0;
  LiftStats lift;
  std::size_t light_merged = 0, light_created = 0;
  std::size_t light_bridging = 0;  ///< segments dropped by CgsmConfig::bridge_guard
  std::size_t group_interval = 0;
  std::vector<HeavyMergeReport> heavy_merges;
  std::size_t instances_before_post = 0, instances_after_post = 0;
  SurfaceMergeReport surfaces;  ///< after the end of scan (zero when off)
  std::size_t instances_without_views = 0;  ///< dropped by IFA
  std::size_t instances = 0;                ///< in the map
  std::size_t views = 0, views_extracted = 0, views_stored = 0;
  std::size_t neighbour_graph_bytes = 0;  ///< 0 when subsets get their own k-d trees
  std::vector<std::string> warnings;

  nlohmann::json toJson() const;
};

/// Lifting and CGSM over a scan.
struct MergedScan {
  std::size_t vertex_count = 0;
  std::vector<Instance> instances;
  std::vector<DetectionRecord> detections;
  std::vector<std::uint32_t> visible_count;
  std::vector<std::string> frame_ids;  ///< per strided index (empty for unread frames)
  VisibilityStore visibility;  ///< the lifting pass's visibility, for IFA (within its budget)
};

/// Lifts every frame's masks and merges them (§1–2). Frames with a non-finite pose are skipped
/// with a warning in the report. Throws InputError for an empty or non-finite scene, a frame
/// without depth or valid K, or detections whose shapes do not match the frame.
MergedScan mergeScan(const FrameSequence& frames, const PointCloud& scene,
                     PerceptionSource& perception, const MappingConfig& config,
                     Progress* progress = nullptr, MappingReport* report = nullptr);

/// IFA (§3) on merged instances: views by re-projection, features re-extracted through the
/// perception source when it can (else the stored detection features), aggregated; instances
/// with no visible view are dropped. Labels are left unset (see labelInstances).
InstanceMap aggregateInstances(MergedScan merged, const FrameSequence& frames,
                               const PointCloud& scene, PerceptionSource& perception,
                               const MappingConfig& config, Progress* progress = nullptr,
                               MappingReport* report = nullptr);

/// mergeScan then aggregateInstances.
InstanceMap buildInstanceMap(const FrameSequence& frames, const PointCloud& scene,
                             PerceptionSource& perception, const MappingConfig& config,
                             Progress* progress = nullptr, MappingReport* report = nullptr);

/// The same on a dataset and its scene cloud.
InstanceMap buildInstanceMap(const Dataset& dataset, PerceptionSource& perception,
                             const MappingConfig& config, Progress* progress = nullptr,
                             MappingReport* report = nullptr);

}  // namespace og
