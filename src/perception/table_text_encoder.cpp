#include "og/perception/table_text_encoder.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>

#include "og/core/error.hpp"
#include "og/io/npy.hpp"
#include "text_normalize.hpp"

namespace fs = std::filesystem;

namespace og {

namespace {

/// Synonyms for names missing from ScanNet-style tables (normalised; used only when the key is
/// not a name of the table and the value is).
const std::vector<std::pair<std::string, std::string>>& builtinAliases() {
  static const std::vector<std::pair<std::string, std::string>> kAliases{
      {"sofa", "couch"},           {"loveseat", "couch"},         {"rug", "mat"},
      {"carpet", "mat"},           {"television", "tv"},          {"fridge", "refrigerator"},
      {"bookcase", "bookshelf"},   {"book shelf", "bookshelf"},   {"cupboard", "cabinet"},
      {"wastebasket", "trash can"}, {"garbage can", "trash can"}, {"trashcan", "trash can"},
      {"dustbin", "trash bin"},    {"houseplant", "potted plant"}, {"painting", "picture"},
      {"photo", "picture"},        {"bedside table", "nightstand"}, {"night stand", "nightstand"},
      {"desk lamp", "lamp"},       {"floor lamp", "lamp"},        {"table lamp", "lamp"},
      {"ceiling lamp", "ceiling light"}, {"dining chair", "chair"}, {"mug", "cup"},
      {"coffee mug", "cup"},       {"computer monitor", "monitor"}, {"screen", "monitor"},
      {"bath tub", "bathtub"},     {"tub", "bathtub"},            {"washbasin", "sink"},
      {"wash basin", "sink"},      {"basin", "sink"},             {"window blinds", "blinds"},
      {"tv cabinet", "tv stand"},  {"sideboard", "cabinet"},      {"stool chair", "stool"},
      {"otherfurniture", "furniture"}, {"other furniture", "furniture"}};
  return kAliases;
}

std::string joinWords(const std::vector<std::string>& words, std::size_t from, std::size_t to) {
  std::string s;
  for (std::size_t i = from; i < to; ++i) {
    if (i > from) s.push_back(' ');
    s += words[i];
  }
  return s;
}

std::vector<std::string> splitTabs(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (char c : line) {
    if (c == '\t') {
      cells.push_back(cell);
      cell.clear();
    } else if (c != '\r') {
      cell.push_back(c);
    }
  }
  cells.push_back(cell);
  return cells;
}

std::vector<std::string> readNames(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "cannot open file");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  while (!lines.empty() && lines.back().empty()) lines.pop_back();
  if (lines.empty()) throw InputError(file, "no class names");
  if (lines.front().find('\t') == std::string::npos) {
    for (std::size_t i = 0; i < lines.size(); ++i)
      if (detail::normalizeText(lines[i]).empty())
        throw InputError(file, "line " + std::to_string(i + 1) + " is empty");
    return lines;
  }
  const auto header = splitTabs(lines.front());
  const auto col = [&](const std::string& n) -> std::ptrdiff_t {
    auto it = std::find(header.begin(), header.end(), n);
    return it == header.end() ? -1 : it - header.begin();
  };
  const auto name_col = col("name"), index_col = col("index");
  if (name_col < 0) throw InputError(file, "TSV header has no 'name' column");
  std::vector<std::pair<long, std::string>> rows;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto cells = splitTabs(lines[i]);
    const std::string where = "line " + std::to_string(i + 1);
    if (static_cast<std::ptrdiff_t>(cells.size()) <= std::max(name_col, index_col))
      throw InputError(file, where + " has too few columns");
    long index = static_cast<long>(i - 1);
    if (index_col >= 0) {
      try {
        std::size_t used = 0;
        index = std::stol(cells[index_col], &used);
        if (used != cells[index_col].size()) throw std::invalid_argument("trailing");
      } catch (const std::exception&) {
        throw InputError(file, where + ": index '" + cells[index_col] + "' is not an integer");
      }
    }
    rows.emplace_back(index, cells[name_col]);
  }
  std::stable_sort(rows.begin(), rows.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> names;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (index_col >= 0 && rows[i].first != static_cast<long>(i))
      throw InputError(file, "indices are not 0.." + std::to_string(rows.size() - 1));
    names.push_back(rows[i].second);
  }
  return names;
}

}  // namespace

TableTextEncoder::TableTextEncoder(std::vector<std::string> names, FeatureMatrix rows,
                                   TableTextEncoderOptions options, std::string name)
    : names_(std::move(names)), rows_(std::move(rows)), options_(std::move(options)),
      name_(std::move(name)) {
  if (names_.size() != rows_.rows())
    throw InputError(name_, std::to_string(names_.size()) + " names for " +
                                std::to_string(rows_.rows()) + " rows");
  if (rows_.dim() == 0 && !names_.empty()) throw InputError(name_, "rows have no values");
  for (std::size_t i = 0; i < rows_.rows(); ++i) {
    for (float x : rows_.row(i))
      if (!std::isfinite(x))
        throw InputError(name_, "row " + std::to_string(i) + " has non-finite values");
    if (norm(rows_.row(i)) == 0.0f)
      throw InputError(name_, "row " + std::to_string(i) + " ('" + names_[i] + "') is zero");
  }
  rows_.normalizeRows();
  for (std::size_t i = 0; i < names_.size(); ++i) {
    const std::string key = detail::normalizeText(names_[i]);
    if (key.empty()) throw InputError(name_, "class name " + std::to_string(i) + " is empty");
    if (!index_.emplace(key, i).second)
      throw InputError(name_, "class name '" + names_[i] + "' appears twice");
    max_words_ = std::max(max_words_, detail::splitWords(key).size());
  }
  // Aliases resolve to rows once; explicit ones must name a class.
  std::map<std::string, std::string> aliases;
  if (options_.builtin_aliases)
    for (const auto& [from, to] : builtinAliases()) aliases[from] = to;
  for (const auto& [from, to] : options_.aliases) {
    const std::string t = detail::normalizeText(to);
    if (!index_.count(t))
      throw InputError(name_, "alias '" + from + "' → '" + to + "': not a class name of the table");
    aliases[detail::normalizeText(from)] = t;
  }
  for (const auto& [from, to] : aliases) {
    auto it = index_.find(to);
    if (it == index_.end() || index_.count(from)) continue;
    index_.emplace(from, it->second);
    max_words_ = std::max(max_words_, detail::splitWords(from).size());
  }
}

TableTextEncoder TableTextEncoder::load(const fs::path& features_npy, const fs::path& names_file,
                                        TableTextEncoderOptions options) {
  const NpyArray array = readNpy(features_npy);
  if (array.shape.size() != 2)
    throw InputError(features_npy, "expected a 2-d (classes, dim) array");
  if (array.dtype != DType::Float16 && array.dtype != DType::Float32 &&
      array.dtype != DType::Float64)
    throw InputError(features_npy, "expected a float16/32/64 array");
  const auto values = array.as<float>();
  FeatureMatrix rows(array.shape[0], array.shape[1]);
  std::copy(values.begin(), values.end(), rows.data());
  auto names = readNames(names_file);
  if (names.size() != rows.rows())
    throw InputError(names_file, "has " + std::to_string(names.size()) + " class names but " +
                                     features_npy.string() + " has " +
                                     std::to_string(rows.rows()) + " rows");
  return TableTextEncoder(std::move(names), std::move(rows), std::move(options),
                          "table:" + features_npy.stem().string());
}

namespace {
fs::path clipFeatures(const fs::path& d) { return d / "clip/scannet200_text_features_vitb.npy"; }
fs::path clipNames(const fs::path& d) { return d / "scannet-meta/scannet200_classes.tsv"; }
}  // namespace

TableTextEncoder TableTextEncoder::clipScanNet200(const fs::path& data_dir,
                                                  TableTextEncoderOptions options) {
  return load(clipFeatures(data_dir), clipNames(data_dir), std::move(options));
}

bool TableTextEncoder::haveClipScanNet200(const fs::path& data_dir) {
  return fs::is_regular_file(clipFeatures(data_dir)) && fs::is_regular_file(clipNames(data_dir));
}

std::optional<std::size_t> TableTextEncoder::findNormalized(const std::string& key) const {
  if (auto it = index_.find(key); it != index_.end()) return it->second;
  const auto space = key.rfind(' ');
  const std::string head = space == std::string::npos ? std::string() : key.substr(0, space + 1);
  const std::string last = space == std::string::npos ? key : key.substr(space + 1);
  for (const auto& s : detail::singularCandidates(last))
    if (auto it = index_.find(head + s); it != index_.end()) return it->second;
  return std::nullopt;
}

std::optional<std::size_t> TableTextEncoder::find(const std::string& text) const {
  return findNormalized(detail::normalizeText(text));
}

std::vector<float> TableTextEncoder::encodeOne(const std::string& text) const {
  const std::string key = detail::normalizeText(text);
  if (auto row = findNormalized(key)) {
    auto r = rows_.row(*row);
    return {r.begin(), r.end()};
  }
  const std::string problem = "TableTextEncoder " + name_ + ": '" + text + "'";
  if (options_.unknown == UnknownText::Error)
    throw InputError(problem + " is not one of its " + std::to_string(names_.size()) +
                     " class names (use a class name, or the known-phrases fallback)");
  const auto words = detail::splitWords(key);
  std::vector<float> sum(dim(), 0.0f);
  std::size_t found = 0;
  for (std::size_t i = 0; i < words.size();) {
    bool matched = false;
    for (std::size_t len = std::min(max_words_, words.size() - i); len >= 1; --len) {
      if (auto row = findNormalized(joinWords(words, i, i + len))) {
        const auto r = rows_.row(*row);
        for (std::size_t k = 0; k < r.size(); ++k) sum[k] += r[k];
        ++found;
        i += len;
        matched = true;
        break;
      }
    }
    if (!matched) ++i;
  }
  if (found == 0) throw InputError(problem + " contains none of its class names");
  normalize(sum);
  return sum;
}

FeatureMatrix TableTextEncoder::encode(const std::vector<std::string>& texts) const {
  FeatureMatrix out(texts.size(), dim());
  for (std::size_t i = 0; i < texts.size(); ++i) {
    const auto v = encodeOne(texts[i]);
    std::copy(v.begin(), v.end(), out.row(i).begin());
  }
  return out;
}

}  // namespace og
