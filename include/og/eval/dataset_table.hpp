#pragma once
// Scores of a dataset: one row per scene and the dataset row, as a table, CSV and JSON.
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

namespace og {

struct DatasetTable {
  struct Row {
    std::string scene;
    std::vector<double> values;  ///< parallel to columns; NaN = no value
  };
  std::vector<std::string> columns;  ///< metric names
  std::vector<Row> scenes;
  Row dataset;              ///< scene = "dataset"
  std::string aggregation;  ///< how the dataset row was made, in words

  /// Fixed-width rows, the dataset row last, then the aggregation line.
  std::string text() const;
  /// "scene,<columns>" then one line per scene and the dataset row (empty cells for NaN).
  std::string csv() const;
  /// {"columns", "scenes": [{scene, <column>: value}], "dataset": {...}, "aggregation"}.
  nlohmann::json json() const;
};

/// The dataset row as the mean of the scene rows per column (NaN cells left out): HOV-SG's
/// per-scene averaging.
DatasetTable::Row meanOverScenes(std::span<const DatasetTable::Row> scenes, std::size_t columns);

}  // namespace og
