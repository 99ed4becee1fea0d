#include "og/perception/clip_tokenizer.hpp"

#include <gtest/gtest.h>

#include "og/core/error.hpp"
#include "testing.hpp"

namespace og {
namespace {

using Ids = std::vector<std::int32_t>;

const ClipTokenizer& tokenizer() {
  static const ClipTokenizer t(testing::dataDir() / "clip/bpe_simple_vocab_16e6.txt.gz");
  return t;
}

// The vocabulary compiled into the program needs no data folder and is CLIP's.
TEST(ClipTokenizer, BuiltInVocabularyIsClips) {
  const ClipTokenizer t = ClipTokenizer::builtin();
  EXPECT_EQ(t.vocabularySize(), 49408u);
  EXPECT_EQ(t.startToken(), 49406);
  EXPECT_EQ(t.endToken(), 49407);
  EXPECT_EQ(t.encode("a photo of a cat"), (Ids{320, 1125, 539, 320, 2368}));
  EXPECT_EQ(t.encode("Hello, World!"), (Ids{3306, 267, 1002, 256}));
  EXPECT_EQ(builtinClipVocabulary().size(), 1356917u);  // third_party/clip, byte for byte
  OG_REQUIRE_DATA("clip/bpe_simple_vocab_16e6.txt.gz");
  const std::string shared = testing::readFileBytes(testing::dataDir() / "clip/bpe_simple_vocab_16e6.txt.gz");
  const auto built_in = builtinClipVocabulary();
  EXPECT_EQ(shared, std::string(built_in.begin(), built_in.end()));
}

TEST(ClipTokenizer, VocabularyHasClipsSizeAndSpecialTokens) {
  OG_REQUIRE_DATA("clip/bpe_simple_vocab_16e6.txt.gz");
  EXPECT_EQ(tokenizer().vocabularySize(), 49408u);
  EXPECT_EQ(tokenizer().startToken(), 49406);
  EXPECT_EQ(tokenizer().endToken(), 49407);
}

TEST(ClipTokenizer, KnownTokenisations) {
  OG_REQUIRE_DATA("clip/bpe_simple_vocab_16e6.txt.gz");
  const ClipTokenizer& t = tokenizer();
  EXPECT_EQ(t.encode("a photo of a cat"), (Ids{320, 1125, 539, 320, 2368}));
  EXPECT_EQ(t.encode("a diagram"), (Ids{320, 22697}));
  EXPECT_EQ(t.encode("a dog"), (Ids{320, 1929}));
  EXPECT_EQ(t.encode("hello world"), (Ids{3306, 1002}));
  // Punctuation ends a word: "," and "!" are the byte tokens 256 + their byte-table index.
  EXPECT_EQ(t.encode("Hello, World!"), (Ids{3306, 267, 1002, 256}));
}

TEST(ClipTokenizer, DigitsAreSingleTokens) {
  OG_REQUIRE_DATA("clip/bpe_simple_vocab_16e6.txt.gz");
  // '0' is byte-table entry 15, so "0</w>" is 256 + 15.
  EXPECT_EQ(tokenizer().encode("2024"), (Ids{273, 271, 273, 275}));
}

TEST(ClipTokenizer, CleansLikeClip) {
  OG_REQUIRE_DATA("clip/bpe_simple_vocab_16e6.txt.gz");
  const ClipTokenizer& t = tokenizer();
  EXPECT_EQ(t.encode("  A   PHOTO\tof\n a CAT  "), t.encode("a photo of a cat"));
  EXPECT_EQ(t.encode("cat &amp; dog"), t.encode("cat & dog"));
  EXPECT_EQ(t.encode("cat &amp;amp; dog"), t.encode("cat & dog"));  // unescaped twice
  EXPECT_EQ(t.encode("&#65; cat"), t.encode("a cat"));
  EXPECT_TRUE(t.encode("").empty());
  EXPECT_TRUE(t.encode(" \t\n").empty());
}

TEST(ClipTokenizer, ContractionsAndSpecialTokens) {
  OG_REQUIRE_DATA("clip/bpe_simple_vocab_16e6.txt.gz");
  const ClipTokenizer& t = tokenizer();
  const Ids dont = t.encode("don't");
  ASSERT_EQ(dont.size(), 2u);
  EXPECT_EQ(t.decode(dont), "don 't");
  EXPECT_EQ(t.encode("<|startoftext|>cat<|endoftext|>"), (Ids{49406, 2368, 49407}));
}

TEST(ClipTokenizer, NonAsciiTextRoundTripsThroughBytes) {
  OG_REQUIRE_DATA("clip/bpe_simple_vocab_16e6.txt.gz");
  const ClipTokenizer& t = tokenizer();
  EXPECT_EQ(t.decode(t.encode("Café Ünïcode")), "café ünïcode");
  EXPECT_EQ(t.encode("ÉCOLE"), t.encode("école"));
  EXPECT_EQ(t.decode(t.encode("a red chair, next to the door.")), "a red chair , next to the door .");
}

TEST(ClipTokenizer, TokenizeAddsEndsPadsAndTruncates) {
  OG_REQUIRE_DATA("clip/bpe_simple_vocab_16e6.txt.gz");
  const ClipTokenizer& t = tokenizer();
  const Ids ids = t.tokenize("a cat");
  ASSERT_EQ(ids.size(), 77u);
  EXPECT_EQ(Ids(ids.begin(), ids.begin() + 4), (Ids{49406, 320, 2368, 49407}));
  EXPECT_TRUE(std::all_of(ids.begin() + 4, ids.end(), [](std::int32_t v) { return v == 0; }));

  std::string long_text;
  for (int i = 0; i < 100; ++i) long_text += "cat ";
  const Ids cut = t.tokenize(long_text, 10);
  ASSERT_EQ(cut.size(), 10u);
  EXPECT_EQ(cut.front(), 49406);
  EXPECT_EQ(cut.back(), 49407);
  EXPECT_EQ(cut[8], 2368);
  EXPECT_THROW(t.tokenize("cat", 1), InputError);
}

TEST(ClipTokenizer, DecodeRejectsUnknownIds) {
  OG_REQUIRE_DATA("clip/bpe_simple_vocab_16e6.txt.gz");
  EXPECT_THROW(tokenizer().decode({49408}), InputError);
  EXPECT_THROW(tokenizer().decode({-1}), InputError);
}

TEST(ClipTokenizer, BadVocabularyFilesNameTheFile) {
  testing::TempDir dir;
  try {
    ClipTokenizer t(dir.path() / "missing.txt.gz");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.txt.gz: file not found"), std::string::npos);
  }
  testing::writeFileBytes(dir.path() / "short.txt", "#version: 0.2\ni n\nt h\n");
  try {
    ClipTokenizer t(dir.path() / "short.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("short.txt"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("merges"), std::string::npos) << e.what();
  }
  OG_REQUIRE_DATA("clip/bpe_simple_vocab_16e6.txt.gz");
  const std::string gz = testing::readFileBytes(testing::dataDir() / "clip/bpe_simple_vocab_16e6.txt.gz");
  testing::writeFileBytes(dir.path() / "cut.txt.gz", gz.substr(0, gz.size() / 2));
  try {
    ClipTokenizer t(dir.path() / "cut.txt.gz");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.txt.gz"), std::string::npos);
  }
}

}  // namespace
}  // namespace og
