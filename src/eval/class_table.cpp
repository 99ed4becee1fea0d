#include "og/eval/class_table.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <unordered_set>

#include "og/core/error.hpp"
#include "og/io/class_tables.hpp"

namespace og {

namespace {

std::vector<std::string> split(std::string_view text, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(sep, start);
    parts.emplace_back(text.substr(start, end == std::string_view::npos ? end : end - start));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return parts;
}

bool parseId(std::string_view text, std::uint32_t& id) {
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, id);
  return ec == std::errc() && ptr == end;
}

struct Builtin {
  ClassTable table;
  std::vector<ScanNet200Split> splits;  // ScanNet200 only, parallel to the table
};

Builtin fromList(const std::string& name, std::span<const BenchmarkClass> list) {
  std::vector<ClassInfo> classes;
  for (const auto& c : list) classes.push_back({c.id, std::string(c.name)});
  return {ClassTable(name, std::move(classes)), {}};
}

Builtin scanNet200() {
  std::vector<ClassInfo> classes;
  std::vector<ScanNet200Split> splits;
  for (const auto& c : scanNet200Classes()) {
    classes.push_back({c.id, std::string(c.name)});
    splits.push_back(c.split);
  }
  return {ClassTable("scannet200", std::move(classes)), std::move(splits)};
}

Builtin replica() {
  std::vector<ClassInfo> classes;
  std::uint32_t id = 0;
  for (const auto name : replicaClassNames()) classes.push_back({id++, std::string(name)});
  return {ClassTable("replica", std::move(classes)), {}};
}

const Builtin& builtin(std::string_view name) {
  static const Builtin s20 = fromList("scannet20", scanNet20Classes());
  static const Builtin s200 = scanNet200();
  static const Builtin nyu40 = fromList("nyu40", nyu40Classes());
  static const Builtin rep = replica();
  if (name == "scannet20") return s20;
  if (name == "scannet200") return s200;
  if (name == "nyu40") return nyu40;
  if (name == "replica") return rep;
  std::string known;
  for (const auto& n : builtinClassTableNames()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("unknown class table '" + std::string(name) + "' (built-in: " + known +
                   "; or give a .tsv file)");
}

}  // namespace

ClassTable::ClassTable(std::string source, std::vector<ClassInfo> classes)
    : source_(std::move(source)), classes_(std::move(classes)) {
  for (std::size_t i = 0; i < classes_.size(); ++i) {
    if (classes_[i].name.empty())
      throw InputError(source_, "class " + std::to_string(classes_[i].id) + " has no name");
    if (!index_.emplace(classes_[i].id, i).second)
      throw InputError(source_, "duplicate class id " + std::to_string(classes_[i].id));
  }
}

std::optional<std::size_t> ClassTable::indexOf(std::uint32_t id) const {
  auto it = index_.find(id);
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

std::optional<std::uint32_t> ClassTable::idOf(std::string_view name) const {
  for (const auto& c : classes_)
    if (c.name == name) return c.id;
  return std::nullopt;
}

std::string ClassTable::nameOf(std::uint32_t id) const {
  auto i = indexOf(id);
  return i ? classes_[*i].name : "class " + std::to_string(id);
}

const std::vector<std::string>& builtinClassTableNames() {
  static const std::vector<std::string> names{"scannet20", "scannet200", "nyu40", "replica"};
  return names;
}

ClassTable builtinClassTable(std::string_view name) { return builtin(name).table; }

std::string scannet200Split(std::string_view name) {
  const Builtin& b = builtin("scannet200");
  const auto& classes = b.table.classes();
  for (std::size_t i = 0; i < classes.size(); ++i) {
    if (classes[i].name != name) continue;
    const ScanNet200Split s = b.splits[i];
    return s == ScanNet200Split::Head ? "head" : s == ScanNet200Split::Common ? "common" : "tail";
  }
  return {};
}

ClassTable readClassTable(const std::filesystem::path& tsv) {
  std::ifstream in(tsv, std::ios::binary);
  if (!in) throw InputError(tsv, "cannot open class table");
  std::string line;
  std::vector<std::string> header;
  int id_col = -1, name_col = -1;
  bool by_name = false;
  std::unordered_set<std::uint32_t> seen;
  std::vector<ClassInfo> classes;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    auto cells = split(line, '\t');
    if (header.empty()) {
      header = cells;
      for (std::size_t c = 0; c < header.size(); ++c)
        if (header[c] == "id") id_col = static_cast<int>(c);
      by_name = std::find(header.begin(), header.end(), "name") != header.end();
      for (const char* wanted : {"name", "category", "raw_category"}) {
        auto it = std::find(header.begin(), header.end(), wanted);
        if (it != header.end()) {
          name_col = static_cast<int>(it - header.begin());
          break;
        }
      }
      if (id_col < 0 || name_col < 0)
        throw InputError(tsv, "class table header needs an 'id' column and a 'name' (or "
                              "'category') column, tab-separated");
      continue;
    }
    const auto need = static_cast<std::size_t>(std::max(id_col, name_col));
    if (cells.size() <= need)
      throw InputError(tsv, "line " + std::to_string(line_no) + ": too few columns");
    ClassInfo info;
    if (!parseId(cells[static_cast<std::size_t>(id_col)], info.id))
      throw InputError(tsv, "line " + std::to_string(line_no) + ": bad class id '" +
                                cells[static_cast<std::size_t>(id_col)] + "'");
    info.name = cells[static_cast<std::size_t>(name_col)];
    // scannetv2-labels.combined.tsv maps several raw categories to one id: the first row wins.
    if (!by_name && !seen.insert(info.id).second) continue;
    classes.push_back(std::move(info));
  }
  if (header.empty()) throw InputError(tsv, "empty class table");
  if (classes.empty()) throw InputError(tsv, "class table has no rows");
  return ClassTable(tsv.string(), std::move(classes));
}

ClassTable classTableFromSpec(const std::string& spec) {
  const auto& names = builtinClassTableNames();
  if (std::find(names.begin(), names.end(), spec) != names.end()) return builtinClassTable(spec);
  if (!std::filesystem::exists(spec)) {
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw InputError(spec, "no such class table file (built-in tables: " + known + ")");
  }
  return readClassTable(spec);
}

}  // namespace og
