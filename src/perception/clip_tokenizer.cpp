#include "og/perception/clip_tokenizer.hpp"

#include <zlib.h>

#include <algorithm>
#include <climits>
#include <fmt/format.h>

#include "og/core/error.hpp"
#include "og/io/file_bytes.hpp"

namespace og {
namespace {

constexpr int kMerges = 49152 - 256 - 2;  // lines 1..48894 of the file, as CLIP reads it

// The bytes, gunzipped when they start with the gzip magic; `source` names them in errors.
std::string maybeGunzip(std::span<const unsigned char> raw, const std::string& source) {
  if (raw.size() < 2 || raw[0] != 0x1f || raw[1] != 0x8b) return std::string(raw.begin(), raw.end());
  z_stream z{};
  if (inflateInit2(&z, 16 + MAX_WBITS) != Z_OK) throw InputError(source, "cannot start gzip");
  std::string out;
  z.next_in = const_cast<unsigned char*>(raw.data());
  z.avail_in = static_cast<uInt>(raw.size());
  char buffer[1 << 16];
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    z.next_out = reinterpret_cast<Bytef*>(buffer);
    z.avail_out = sizeof(buffer);
    rc = inflate(&z, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END) {
      inflateEnd(&z);
      throw InputError(source, "truncated or corrupt gzip data");
    }
    out.append(buffer, sizeof(buffer) - z.avail_out);
    if (rc == Z_OK && z.avail_in == 0 && z.avail_out != 0) {
      inflateEnd(&z);
      throw InputError(source, "truncated gzip data");
    }
  }
  inflateEnd(&z);
  return out;
}

std::string readMaybeGzip(const std::filesystem::path& file) {
  const std::vector<unsigned char> raw = readFileBytes<unsigned char>(file);
  return maybeGunzip(raw, file.string());
}

void appendUtf8(std::string& out, char32_t c) {
  if (c < 0x80) {
    out += static_cast<char>(c);
  } else if (c < 0x800) {
    out += static_cast<char>(0xC0 | (c >> 6));
    out += static_cast<char>(0x80 | (c & 0x3F));
  } else if (c < 0x10000) {
    out += static_cast<char>(0xE0 | (c >> 12));
    out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (c & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (c >> 18));
    out += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (c & 0x3F));
  }
}

/// Code points of UTF-8 text; an invalid byte becomes U+FFFD, as Python's "replace".
std::u32string decodeUtf8(const std::string& s) {
  std::u32string out;
  for (std::size_t i = 0; i < s.size();) {
    const auto b = static_cast<unsigned char>(s[i]);
    const int n = b < 0x80 ? 0 : (b >> 5) == 6 ? 1 : (b >> 4) == 14 ? 2 : (b >> 3) == 30 ? 3 : -1;
    if (n < 0 || i + static_cast<std::size_t>(n) >= s.size() + (n == 0 ? 1 : 0)) {
      out += U'\uFFFD';
      ++i;
      continue;
    }
    char32_t c = n == 0 ? b : n == 1 ? (b & 0x1F) : n == 2 ? (b & 0x0F) : (b & 0x07);
    bool ok = true;
    for (int k = 1; k <= n; ++k) {
      const auto cb = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      if ((cb & 0xC0) != 0x80) ok = false;
      c = (c << 6) | (cb & 0x3F);
    }
    if (!ok) {
      out += U'\uFFFD';
      ++i;
      continue;
    }
    out += c;
    i += static_cast<std::size_t>(n) + 1;
  }
  return out;
}

std::string encodeUtf8(const std::u32string& s) {
  std::string out;
  for (char32_t c : s) appendUtf8(out, c);
  return out;
}

bool inRange(char32_t c, char32_t a, char32_t b) { return c >= a && c <= b; }

/// Python's \s for str patterns.
bool isSpace(char32_t c) {
  return inRange(c, 0x09, 0x0D) || inRange(c, 0x1C, 0x20) || c == 0x85 || c == 0xA0 ||
         c == 0x1680 || inRange(c, 0x2000, 0x200A) || c == 0x2028 || c == 0x2029 ||
         c == 0x202F || c == 0x205F || c == 0x3000;
}

/// \p{N} for the blocks CLIP text meets in practice.
bool isNumber(char32_t c) {
  return inRange(c, '0', '9') || c == 0xB2 || c == 0xB3 || c == 0xB9 || inRange(c, 0xBC, 0xBE) ||
         inRange(c, 0x660, 0x669) || inRange(c, 0x6F0, 0x6F9) || inRange(c, 0x966, 0x96F) ||
         inRange(c, 0xE50, 0xE59) || c == 0x2070 || inRange(c, 0x2074, 0x2079) ||
         inRange(c, 0x2080, 0x2089) || inRange(c, 0x2150, 0x2182) || inRange(c, 0x2185, 0x2189) ||
         inRange(c, 0x2460, 0x249B) || c == 0x3007 || inRange(c, 0x3021, 0x3029) ||
         inRange(c, 0xFF10, 0xFF19);
}

/// \p{L} for the same blocks.
bool isLetter(char32_t c) {
  if (c < 0x80) return inRange(c, 'a', 'z') || inRange(c, 'A', 'Z');
  if (c == 0xAA || c == 0xB5 || c == 0xBA) return true;
  if (inRange(c, 0xC0, 0xFF)) return c != 0xD7 && c != 0xF7;
  if (inRange(c, 0x100, 0x2C1) || inRange(c, 0x2C6, 0x2D1) || inRange(c, 0x2E0, 0x2E4)) return true;
  if (inRange(c, 0x370, 0x3FF))
    return c != 0x375 && c != 0x37E && c != 0x384 && c != 0x385 && c != 0x387 && c != 0x3F6 &&
           !inRange(c, 0x378, 0x379) && !inRange(c, 0x380, 0x383) && c != 0x38B && c != 0x38D &&
           c != 0x3A2;
  if (inRange(c, 0x400, 0x481) || inRange(c, 0x48A, 0x52F)) return true;
  if (inRange(c, 0x531, 0x556) || inRange(c, 0x560, 0x588)) return true;
  if (inRange(c, 0x5D0, 0x5EA) || inRange(c, 0x5EF, 0x5F2)) return true;
  if (inRange(c, 0x620, 0x64A) || inRange(c, 0x671, 0x6D3) || c == 0x6D5) return true;
  if (inRange(c, 0x904, 0x939) || c == 0x93D || c == 0x950 || inRange(c, 0x958, 0x961)) return true;
  if (inRange(c, 0xE01, 0xE30) || c == 0xE32 || c == 0xE33 || inRange(c, 0xE40, 0xE46)) return true;
  if (inRange(c, 0x1E00, 0x1FFF)) return true;  // Latin/Greek extended (a few gaps count as letters)
  if (inRange(c, 0x3041, 0x3096) || inRange(c, 0x309D, 0x309F) || inRange(c, 0x30A1, 0x30FA) ||
      inRange(c, 0x30FC, 0x30FF))
    return true;
  if (inRange(c, 0x3400, 0x4DBF) || inRange(c, 0x4E00, 0x9FFF) || inRange(c, 0xAC00, 0xD7A3))
    return true;
  if (inRange(c, 0x1100, 0x11FF) || inRange(c, 0x3131, 0x318E)) return true;
  return inRange(c, 0xFF21, 0xFF3A) || inRange(c, 0xFF41, 0xFF5A) || inRange(c, 0xFF66, 0xFFDC);
}

/// Python's str.lower() for the same blocks (one code point to one, except İ).
void appendLower(std::u32string& out, char32_t c) {
  if (inRange(c, 'A', 'Z') || (inRange(c, 0xC0, 0xDE) && c != 0xD7)) {
    out += c + 0x20;
  } else if (c == 0x130) {
    out += U"i\u0307";
  } else if ((inRange(c, 0x100, 0x137) || inRange(c, 0x14A, 0x177)) && c % 2 == 0) {
    out += c + 1;
  } else if ((inRange(c, 0x139, 0x148) || inRange(c, 0x179, 0x17E)) && c % 2 == 1) {
    out += c + 1;
  } else if (c == 0x178) {
    out += 0xFF;
  } else if (inRange(c, 0x391, 0x3AB) && c != 0x3A2) {
    out += c + 0x20;
  } else if (c == 0x386) {
    out += 0x3AC;
  } else if (inRange(c, 0x388, 0x38A)) {
    out += c + 37;
  } else if (c == 0x38C) {
    out += 0x3CC;
  } else if (c == 0x38E || c == 0x38F) {
    out += c + 63;
  } else if (inRange(c, 0x410, 0x42F)) {
    out += c + 0x20;
  } else if (inRange(c, 0x400, 0x40F)) {
    out += c + 0x50;
  } else if ((inRange(c, 0x460, 0x481) || inRange(c, 0x48A, 0x4BF) || inRange(c, 0x4D0, 0x52F)) &&
             c % 2 == 0) {
    out += c + 1;
  } else if (inRange(c, 0x531, 0x556)) {
    out += c + 0x30;
  } else if (inRange(c, 0xFF21, 0xFF3A)) {
    out += c + 0x20;
  } else {
    out += c;
  }
}

/// html.unescape for numeric references and the entities text commonly carries.
std::u32string htmlUnescape(const std::u32string& s) {
  static const std::pair<const char32_t*, char32_t> named[] = {
      {U"amp", U'&'},   {U"lt", U'<'},     {U"gt", U'>'},     {U"quot", U'"'},
      {U"apos", U'\''}, {U"nbsp", 0xA0},   {U"copy", 0xA9},   {U"reg", 0xAE},
      {U"deg", 0xB0},   {U"hellip", 0x2026}, {U"ndash", 0x2013}, {U"mdash", 0x2014},
      {U"lsquo", 0x2018}, {U"rsquo", 0x2019}, {U"ldquo", 0x201C}, {U"rdquo", 0x201D}};
  std::u32string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != U'&') {
      out += s[i];
      continue;
    }
    bool done = false;
    if (i + 2 < s.size() && s[i + 1] == U'#') {
      const bool hex = s[i + 2] == U'x' || s[i + 2] == U'X';
      std::size_t j = i + (hex ? 3 : 2);
      std::uint32_t v = 0;
      std::size_t digits = 0;
      while (j < s.size() && digits < 8) {
        const char32_t d = s[j];
        int value = -1;
        if (inRange(d, '0', '9')) value = static_cast<int>(d - '0');
        else if (hex && inRange(d, 'a', 'f')) value = static_cast<int>(d - 'a' + 10);
        else if (hex && inRange(d, 'A', 'F')) value = static_cast<int>(d - 'A' + 10);
        if (value < 0) break;
        v = v * (hex ? 16u : 10u) + static_cast<std::uint32_t>(value);
        ++j;
        ++digits;
      }
      if (digits > 0) {
        const bool valid = v != 0 && v <= 0x10FFFF && !(v >= 0xD800 && v <= 0xDFFF);
        out += valid ? static_cast<char32_t>(v) : U'\uFFFD';
        i = (j < s.size() && s[j] == U';') ? j : j - 1;
        done = true;
      }
    } else {
      for (const auto& [name, value] : named) {
        const std::u32string n(name);
        if (s.compare(i + 1, n.size(), n) == 0) {
          out += value;
          i += n.size();
          if (i + 1 < s.size() && s[i + 1] == U';') ++i;
          done = true;
          break;
        }
      }
    }
    if (!done) out += U'&';
  }
  return out;
}

/// basic_clean + whitespace_clean + lower, as CLIP does before splitting.
std::u32string cleanText(const std::string& text) {
  const std::u32string unescaped = htmlUnescape(htmlUnescape(decodeUtf8(text)));
  std::u32string collapsed;
  bool space = false;
  for (char32_t c : unescaped) {
    if (isSpace(c)) {
      space = true;
      continue;
    }
    if (space && !collapsed.empty()) collapsed += U' ';
    space = false;
    collapsed += c;
  }
  std::u32string lower;
  for (char32_t c : collapsed) appendLower(lower, c);
  return lower;
}

/// CLIP's pattern: <|startoftext|>|<|endoftext|>|'s|'t|'re|'ve|'m|'ll|'d|\p{L}+|\p{N}|[^\s\p{L}\p{N}]+
std::vector<std::u32string> splitWords(const std::u32string& s) {
  static const std::u32string specials[] = {U"<|startoftext|>", U"<|endoftext|>", U"'s", U"'t",
                                            U"'re", U"'ve", U"'m", U"'ll", U"'d"};
  std::vector<std::u32string> words;
  std::size_t i = 0;
  while (i < s.size()) {
    bool matched = false;
    for (const auto& sp : specials) {
      if (s.compare(i, sp.size(), sp) == 0) {
        words.push_back(sp);
        i += sp.size();
        matched = true;
        break;
      }
    }
    if (matched) continue;
    const char32_t c = s[i];
    std::size_t j = i + 1;
    if (isLetter(c)) {
      while (j < s.size() && isLetter(s[j])) ++j;
    } else if (isNumber(c)) {
    } else if (isSpace(c)) {
      ++i;
      continue;
    } else {
      while (j < s.size() && !isSpace(s[j]) && !isLetter(s[j]) && !isNumber(s[j])) ++j;
    }
    words.push_back(s.substr(i, j - i));
    i = j;
  }
  return words;
}

}  // namespace

ClipTokenizer::ClipTokenizer(const std::filesystem::path& vocabulary)
    : ClipTokenizer(readMaybeGzip(vocabulary), vocabulary.string()) {}

ClipTokenizer ClipTokenizer::builtin() {
  static const std::string text = maybeGunzip(builtinClipVocabulary(), "the built-in CLIP vocabulary");
  return ClipTokenizer(text, "the built-in CLIP vocabulary");
}

ClipTokenizer::ClipTokenizer(const std::string& text, const std::string& vocabulary) {
  // bytes_to_unicode: printable bytes map to themselves, the others to 256 + n.
  std::vector<int> bytes;
  for (int b = '!'; b <= '~'; ++b) bytes.push_back(b);
  for (int b = 0xA1; b <= 0xAC; ++b) bytes.push_back(b);
  for (int b = 0xAE; b <= 0xFF; ++b) bytes.push_back(b);
  std::vector<char32_t> chars(bytes.begin(), bytes.end());
  int extra = 0;
  for (int b = 0; b < 256; ++b) {
    if (std::find(bytes.begin(), bytes.end(), b) == bytes.end()) {
      bytes.push_back(b);
      chars.push_back(static_cast<char32_t>(256 + extra++));
    }
  }
  for (std::size_t k = 0; k < bytes.size(); ++k) {
    byte_to_unicode_[bytes[k]].clear();
    appendUtf8(byte_to_unicode_[bytes[k]], chars[k]);
  }
  for (std::size_t k = 0; k < bytes.size(); ++k) tokens_.push_back(byte_to_unicode_[bytes[k]]);
  for (std::size_t k = 0; k < bytes.size(); ++k) tokens_.push_back(byte_to_unicode_[bytes[k]] + "</w>");

  std::size_t pos = text.find('\n');
  if (pos == std::string::npos) throw InputError(vocabulary, "not a CLIP BPE vocabulary (one line)");
  ++pos;  // the first line is a version header
  for (int rank = 0; rank < kMerges; ++rank) {
    const std::size_t eol = text.find('\n', pos);
    const std::string line = text.substr(pos, eol == std::string::npos ? std::string::npos : eol - pos);
    const std::size_t space = line.find(' ');
    if (line.empty() || space == std::string::npos || space == 0 || space + 1 >= line.size() ||
        line.find(' ', space + 1) != std::string::npos) {
      throw InputError(vocabulary, fmt::format("merge line {} is not two symbols (\"{}\"); a CLIP "
                                               "vocabulary has {} merges",
                                               rank + 2, line.substr(0, 40), kMerges));
    }
    ranks_.emplace(line, rank);
    tokens_.push_back(line.substr(0, space) + line.substr(space + 1));
    if (eol == std::string::npos) {
      if (rank + 1 < kMerges)
        throw InputError(vocabulary, fmt::format("only {} merges, expected {}", rank + 1, kMerges));
      break;
    }
    pos = eol + 1;
  }
  start_ = static_cast<std::int32_t>(tokens_.size());
  tokens_.push_back("<|startoftext|>");
  end_ = static_cast<std::int32_t>(tokens_.size());
  tokens_.push_back("<|endoftext|>");
  ids_.reserve(tokens_.size());
  for (std::size_t k = 0; k < tokens_.size(); ++k)
    ids_.emplace(tokens_[k], static_cast<std::int32_t>(k));
}

std::vector<std::string> ClipTokenizer::bpe(const std::string& word) const {
  // Symbols: one per byte-level character (UTF-8 of the mapped code point), "</w>" on the last.
  std::vector<std::string> symbols;
  for (std::size_t i = 0; i < word.size();) {
    const auto b = static_cast<unsigned char>(word[i]);
    const std::size_t n = b < 0x80 ? 1 : (b >> 5) == 6 ? 2 : (b >> 4) == 14 ? 3 : 4;
    symbols.push_back(word.substr(i, n));
    i += n;
  }
  if (symbols.empty()) return {};
  symbols.back() += "</w>";
  while (symbols.size() > 1) {
    int best = INT_MAX;
    std::size_t at = 0;
    for (std::size_t k = 0; k + 1 < symbols.size(); ++k) {
      const auto it = ranks_.find(symbols[k] + ' ' + symbols[k + 1]);
      if (it != ranks_.end() && it->second < best) {
        best = it->second;
        at = k;
      }
    }
    if (best == INT_MAX) break;
    // Merge every non-overlapping occurrence of the best pair, left to right.
    const std::string first = symbols[at], second = symbols[at + 1];
    std::vector<std::string> merged;
    merged.reserve(symbols.size());
    for (std::size_t k = 0; k < symbols.size();) {
      if (k + 1 < symbols.size() && symbols[k] == first && symbols[k + 1] == second) {
        merged.push_back(first + second);
        k += 2;
      } else {
        merged.push_back(symbols[k]);
        ++k;
      }
    }
    symbols = std::move(merged);
  }
  return symbols;
}

std::vector<std::int32_t> ClipTokenizer::encode(const std::string& text) const {
  std::vector<std::int32_t> ids;
  for (const std::u32string& word : splitWords(cleanText(text))) {
    if (word == U"<|startoftext|>") {
      ids.push_back(start_);
      continue;
    }
    if (word == U"<|endoftext|>") {
      ids.push_back(end_);
      continue;
    }
    std::string mapped;
    for (unsigned char b : encodeUtf8(word)) mapped += byte_to_unicode_[b];
    for (const std::string& symbol : bpe(mapped)) ids.push_back(ids_.at(symbol));
  }
  return ids;
}

std::vector<std::int32_t> ClipTokenizer::tokenize(const std::string& text, int context_length) const {
  if (context_length < 2) throw InputError(fmt::format("context length {} is below 2", context_length));
  std::vector<std::int32_t> ids{start_};
  const std::vector<std::int32_t> body = encode(text);
  ids.insert(ids.end(), body.begin(), body.end());
  ids.push_back(end_);
  const auto length = static_cast<std::size_t>(context_length);
  if (ids.size() > length) {
    ids.resize(length);
    ids.back() = end_;
  }
  ids.resize(length, 0);
  return ids;
}

std::string ClipTokenizer::decode(const std::vector<std::int32_t>& ids) const {
  // Token text back to bytes through the inverse byte map.
  std::unordered_map<char32_t, unsigned char> inverse;
  for (int b = 0; b < 256; ++b) inverse[decodeUtf8(byte_to_unicode_[b])[0]] = static_cast<unsigned char>(b);
  std::string out;
  for (std::int32_t id : ids) {
    if (id < 0 || static_cast<std::size_t>(id) >= tokens_.size())
      throw InputError(fmt::format("token id {} is outside the vocabulary", id));
    if (id == start_ || id == end_) continue;
    std::string token = tokens_[static_cast<std::size_t>(id)];
    const bool word_end = token.size() >= 4 && token.compare(token.size() - 4, 4, "</w>") == 0;
    if (word_end) token.resize(token.size() - 4);
    for (char32_t c : decodeUtf8(token)) {
      const auto it = inverse.find(c);
      if (it != inverse.end()) out += static_cast<char>(it->second);
    }
    if (word_end) out += ' ';
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

}  // namespace og
