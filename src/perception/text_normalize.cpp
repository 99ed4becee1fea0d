#include "text_normalize.hpp"

#include <array>
#include <string_view>

namespace og::detail {

std::string normalizeText(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  bool space = false;
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    const bool is_space = u == ' ' || u == '\t' || u == '\n' || u == '\r' || u == '\v' ||
                          u == '\f' || c == '_' || c == '-';
    if (is_space) {
      space = !out.empty();
      continue;
    }
    if (space) out.push_back(' ');
    space = false;
    out.push_back(u >= 'A' && u <= 'Z' ? static_cast<char>(u - 'A' + 'a') : c);
  }
  return out;
}

std::vector<std::string> splitWords(const std::string& normalized) {
  std::vector<std::string> words;
  std::string word;
  for (char c : normalized) {
    if (c == ' ') {
      if (!word.empty()) words.push_back(std::move(word));
      word.clear();
    } else {
      word.push_back(c);
    }
  }
  if (!word.empty()) words.push_back(std::move(word));
  return words;
}

std::vector<std::string> singularCandidates(const std::string& w) {
  std::vector<std::string> out;
  if (w.size() < 3 || !w.ends_with("s") || w.ends_with("ss") || w.ends_with("us") ||
      w.ends_with("is"))
    return out;
  const std::string stem = w.substr(0, w.size() - 1);  // drop "s"
  if (w.ends_with("ies") && w.size() > 4) out.push_back(w.substr(0, w.size() - 3) + "y");
  if (w.ends_with("ves") && w.size() > 4) {
    const std::string base = w.substr(0, w.size() - 3);
    const char before = base.back();
    if (before == 'l' || before == 'a' || before == 'r') out.push_back(base + "f");  // shelves
    if (before == 'i') out.push_back(base + "fe");                                 // knives
  }
  if (w.ends_with("ches") || w.ends_with("shes") || w.ends_with("xes") || w.ends_with("sses"))
    out.push_back(w.substr(0, w.size() - 2));  // benches, dishes, boxes, glasses
  out.push_back(stem);
  return out;
}

std::string singular(const std::string& word) {
  const auto c = singularCandidates(word);
  return c.empty() ? word : c.front();
}

bool isStopWord(const std::string& word) {
  static constexpr std::array<std::string_view, 20> kStop{
      "a",    "an",   "the", "of",   "with", "and", "on",  "in",   "at",   "to",
      "for",  "by",   "from", "some", "this", "that", "its", "near", "into", "one"};
  for (auto s : kStop)
    if (word == s) return true;
  return false;
}

}  // namespace og::detail
