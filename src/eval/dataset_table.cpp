#include "og/eval/dataset_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace og {
namespace {

nlohmann::json finiteOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

nlohmann::json rowJson(const DatasetTable::Row& r, const std::vector<std::string>& columns) {
  nlohmann::json j{{"scene", r.scene}};
  for (std::size_t c = 0; c < columns.size(); ++c)
    j[columns[c]] = finiteOrNull(c < r.values.size() ? r.values[c] : NAN);
  return j;
}

}  // namespace

std::string DatasetTable::text() const {
  std::size_t width = 7;
  for (const Row& r : scenes) width = std::max(width, r.scene.size());
  std::string out = fmt::format("{:<{}}", "scene", width);
  for (const auto& c : columns) out += fmt::format(" {:>9}", c);
  out += "\n";
  const auto line = [&](const Row& r) {
    std::string s = fmt::format("{:<{}}", r.scene, width);
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const double v = c < r.values.size() ? r.values[c] : NAN;
      s += std::isfinite(v) ? fmt::format(" {:>9.3f}", v) : fmt::format(" {:>9}", "-");
    }
    return s + "\n";
  };
  for (const Row& r : scenes) out += line(r);
  out += std::string(width + 10 * columns.size(), '-') + "\n" + line(dataset);
  if (!aggregation.empty()) out += "dataset row: " + aggregation + "\n";
  return out;
}

std::string DatasetTable::csv() const {
  std::string out = "scene";
  for (const auto& c : columns) out += "," + c;
  out += "\n";
  const auto line = [&](const Row& r) {
    std::string s = r.scene.find(',') == std::string::npos ? r.scene : "\"" + r.scene + "\"";
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const double v = c < r.values.size() ? r.values[c] : NAN;
      s += std::isfinite(v) ? fmt::format(",{:.6g}", v) : std::string(",");
    }
    return s + "\n";
  };
  for (const Row& r : scenes) out += line(r);
  return out + line(dataset);
}

nlohmann::json DatasetTable::json() const {
  nlohmann::json rows = nlohmann::json::array();
  for (const Row& r : scenes) rows.push_back(rowJson(r, columns));
  return {{"columns", columns}, {"scenes", rows}, {"dataset", rowJson(dataset, columns)},
          {"aggregation", aggregation}};
}

DatasetTable::Row meanOverScenes(std::span<const DatasetTable::Row> scenes, std::size_t columns) {
  DatasetTable::Row row{"dataset", std::vector<double>(columns, NAN)};
  for (std::size_t c = 0; c < columns; ++c) {
    double sum = 0.0;
    std::size_t n = 0;
    for (const auto& r : scenes)
      if (c < r.values.size() && std::isfinite(r.values[c])) {
        sum += r.values[c];
        ++n;
      }
    if (n) row.values[c] = sum / static_cast<double>(n);
  }
  return row;
}

}  // namespace og
