#include "og/planning/path_file.hpp"

#include <fmt/format.h>

#include <ostream>

#include "og/io/atomic_output.hpp"

namespace og {

void writePathPly(const std::filesystem::path& file, std::span<const Eigen::Vector3d> pts) {
  writeFileAtomic(file, [&](std::ostream& out) {
    out << "ply\nformat ascii 1.0\ncomment octree-graph plan: path polyline\n";
    out << "element vertex " << pts.size()
        << "\nproperty float x\nproperty float y\nproperty float z\n";
    out << "element edge " << (pts.empty() ? 0 : pts.size() - 1)
        << "\nproperty int vertex1\nproperty int vertex2\n";
    out << "end_header\n";
    for (const auto& p : pts) out << fmt::format("{:.5f} {:.5f} {:.5f}\n", p.x(), p.y(), p.z());
    for (std::size_t i = 1; i < pts.size(); ++i) out << (i - 1) << " " << i << "\n";
  });
}

}  // namespace og
