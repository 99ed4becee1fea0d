#include "og/io/ground_truth.hpp"

#include <string>

#include "og/core/error.hpp"

namespace og {

std::map<std::uint32_t, std::uint32_t> majorityClassPerInstance(
    std::span<const std::uint32_t> instance, std::span<const std::uint32_t> semantic,
    std::span<const std::uint8_t> counted) {
  if (instance.size() != semantic.size())
    throw InputError("instance ids have " + std::to_string(instance.size()) +
                     " vertices but semantic ids have " + std::to_string(semantic.size()));
  if (!counted.empty() && counted.size() != instance.size())
    throw InputError("instance ids have " + std::to_string(instance.size()) +
                     " vertices but the vote mask has " + std::to_string(counted.size()));
  std::map<std::uint32_t, std::map<std::uint32_t, std::size_t>> votes;
  for (std::size_t v = 0; v < instance.size(); ++v)
    if (instance[v] != 0 && (counted.empty() || counted[v] != 0)) ++votes[instance[v]][semantic[v]];
  std::map<std::uint32_t, std::uint32_t> classes;
  for (const auto& [inst, counts] : votes) {
    std::uint32_t best = 0;
    std::size_t best_count = 0;
    for (const auto& [cls, count] : counts)  // ascending class id: the smallest wins a tie
      if (count > best_count) {
        best = cls;
        best_count = count;
      }
    classes[inst] = best;
  }
  return classes;
}

}  // namespace og
