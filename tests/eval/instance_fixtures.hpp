#pragma once
// Hand-made instance-evaluation scenes the eval tests share.
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "og/eval/instance_ap.hpp"

namespace og::testing {

/// Vertices begin … end − 1.
inline VertexSet range(VertexId begin, VertexId end) {
  std::vector<VertexId> ids;
  for (VertexId v = begin; v < end; ++v) ids.push_back(v);
  return VertexSet::fromSorted(std::move(ids));
}

/// wall 1, chair 2, floor 3, table 4.
inline const ClassTable& instanceTable() {
  static const ClassTable t("test", {{1, "wall"}, {2, "chair"}, {3, "floor"}, {4, "table"}});
  return t;
}

/// 850 vertices: chair A 0–149 (instance 1), table B 150–349 (2), wall W 350–649 (3, a class the
/// benchmark leaves out, so void in class-aware AP), unannotated 650–849; no predictions.
inline InstanceScene baseScene() {
  InstanceScene s;
  s.name = "scene";
  s.gt_instance.assign(850, 0);
  for (VertexId v = 0; v < 150; ++v) s.gt_instance[v] = 1;
  for (VertexId v = 150; v < 350; ++v) s.gt_instance[v] = 2;
  for (VertexId v = 350; v < 650; ++v) s.gt_instance[v] = 3;
  s.gt_class = {{1, 2}, {2, 4}, {3, 1}};
  return s;
}

/// The evaluator on one scene with instanceTable().
inline InstanceApResult runScene(const InstanceScene& s, const InstanceEvalConfig& config = {}) {
  return evaluateInstances(std::span<const InstanceScene>(&s, 1), instanceTable(), config);
}

/// The result of one class by name.
inline const ClassAp& classResult(const InstanceApResult& r, const std::string& name) {
  for (const auto& c : r.classes)
    if (c.name == name) return c;
  throw std::runtime_error("no class " + name);
}

}  // namespace og::testing
