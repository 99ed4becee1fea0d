#include "og/mapping/instance_map.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace og {
namespace {

std::vector<std::int32_t> paint(const InstanceMap& map, bool labels, PaintOrder paint_order) {
  std::vector<std::int32_t> out(map.vertex_count, -1);
  std::vector<std::size_t> order(map.instances.size());
  std::iota(order.begin(), order.end(), 0);
  if (paint_order == PaintOrder::LargestFirst)
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return map.instances[a].size() > map.instances[b].size();
    });
  for (std::size_t i : order) {
    const MapInstance& inst = map.instances[i];
    const std::int32_t value = labels ? inst.label : static_cast<std::int32_t>(i);
    for (VertexId v : inst.vertices) {
      if (v >= out.size()) throw std::out_of_range("paintInstances: vertex id out of range");
      out[v] = value;
    }
  }
  return out;
}

}  // namespace

std::vector<std::int32_t> paintInstances(const InstanceMap& map, PaintOrder order) {
  return paint(map, false, order);
}

std::vector<std::int32_t> paintLabels(const InstanceMap& map, PaintOrder order) {
  return paint(map, true, order);
}

}  // namespace og
