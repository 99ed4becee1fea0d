#pragma once
// The CLIP byte-pair-encoding tokenizer (OpenAI CLIP / open_clip), exact for the vocabulary file.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

namespace og {

/// Text → CLIP token ids. Clean-up as CLIP: HTML entities unescaped (twice), whitespace runs to
/// one space, trimmed, lower-cased; words split by CLIP's pattern; byte-level BPE with the
/// merges of bpe_simple_vocab_16e6.txt.gz (49 408 ids; <|startoftext|> 49406, <|endoftext|>
/// 49407). ftfy's mojibake repair is not done; letters/digits outside the Latin, Greek,
/// Cyrillic, Armenian, Hebrew, Arabic, Indic, Thai, CJK, Kana and Hangul blocks count as
/// punctuation.
class ClipTokenizer {
 public:
  /// Loads the merges from a .txt.gz (or plain .txt) file. InputError when missing or malformed.
  explicit ClipTokenizer(const std::filesystem::path& vocabulary);
  /// The vocabulary compiled into the program (third_party/clip, OpenAI CLIP, MIT): for CLIP
  /// model folders whose clip.json names none.
  static ClipTokenizer builtin();

  /// Token ids of the text, without start/end tokens.
  std::vector<std::int32_t> encode(const std::string& text) const;
  /// Start + encode + end, truncated to context_length (the last kept id becomes the end token),
  /// zero-padded to context_length.
  std::vector<std::int32_t> tokenize(const std::string& text, int context_length = 77) const;
  /// Ids back to text ("</w>" ends a word); for checks and messages.
  std::string decode(const std::vector<std::int32_t>& ids) const;

  std::int32_t startToken() const noexcept { return start_; }
  std::int32_t endToken() const noexcept { return end_; }
  std::size_t vocabularySize() const noexcept { return tokens_.size(); }

 private:
  ClipTokenizer(const std::string& text, const std::string& vocabulary);  // text: the merges file
  std::vector<std::string> bpe(const std::string& word) const;

  std::unordered_map<std::string, std::int32_t> ids_;
  std::vector<std::string> tokens_;
  std::unordered_map<std::string, int> ranks_;  ///< "first second" → merge rank
  std::string byte_to_unicode_[256];
  std::int32_t start_ = 0, end_ = 0;
};

/// bpe_simple_vocab_16e6.txt.gz as compiled into the program (gzip bytes).
std::span<const unsigned char> builtinClipVocabulary();

}  // namespace og
