#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "og/core/error.hpp"
#include "og/io/npy.hpp"
#include "og/perception/default_text_encoder.hpp"
#include "og/perception/hash_text_encoder.hpp"
#include "og/perception/table_text_encoder.hpp"
#include "testing.hpp"

namespace og {
namespace {

using ::testing::HasSubstr;

float cos1(const TextEncoder& e, const std::string& a, const std::string& b) {
  const auto f = e.encode({a, b});
  return dot(f.row(0), f.row(1));
}

TEST(HashTextEncoder, UnitRowsSameTextSameVector) {
  HashTextEncoder e;
  EXPECT_EQ(e.dim(), 512u);
  EXPECT_EQ(e.name(), "hash-512");
  const auto f = e.encode({"chair", "office chair", "chair"});
  ASSERT_EQ(f.rows(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(norm(f.row(i)), 1.0f, 1e-5f);
  EXPECT_TRUE(std::equal(f.row(0).begin(), f.row(0).end(), f.row(2).begin()));
  EXPECT_EQ(HashTextEncoder().encode({"lamp"}), e.encode({"lamp"}));  // no hidden state
  HashTextEncoderConfig other;
  other.seed = 5;
  EXPECT_NE(HashTextEncoder(other).encode({"lamp"}), e.encode({"lamp"}));
}

TEST(HashTextEncoder, UnrelatedWordsHaveClipLikeCosine) {
  HashTextEncoder e;
  const std::vector<std::string> words{"chair", "table", "lamp",  "sofa",   "bed",   "plant",
                                       "door",  "sink",  "toilet", "window", "shelf", "tv",
                                       "rug",   "desk",  "pillow", "book"};
  const auto f = e.encode(words);
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < words.size(); ++i)
    for (std::size_t j = i + 1; j < words.size(); ++j) {
      const float c = dot(f.row(i), f.row(j));
      EXPECT_GT(c, 0.65f) << words[i] << " / " << words[j];
      EXPECT_LT(c, 0.85f) << words[i] << " / " << words[j];
      sum += c;
      ++n;
    }
  std::printf("[ measured ] hash encoder: mean cosine of %d unrelated word pairs %.4f\n", n, sum / n);
  EXPECT_NEAR(sum / n, 0.75, 0.01);
  HashTextEncoderConfig c;
  c.shared = 0.5;
  c.dim = 2048;
  HashTextEncoder wide(c);
  EXPECT_EQ(wide.dim(), 2048u);
  EXPECT_NEAR(cos1(wide, "chair", "table"), 0.5, 0.03);
}

TEST(HashTextEncoder, PhrasesAreCloserToTheirWords) {
  HashTextEncoder e;
  std::printf("[ measured ] hash encoder: office chair~chair %.3f, ~table %.3f, ~office %.3f\n",
              cos1(e, "office chair", "chair"), cos1(e, "office chair", "table"),
              cos1(e, "office chair", "office"));
  EXPECT_GT(cos1(e, "office chair", "chair"), cos1(e, "office chair", "table") + 0.1f);
  EXPECT_GT(cos1(e, "office chair", "chair"), cos1(e, "office chair", "office"));  // head word
  EXPECT_GT(cos1(e, "a brown wooden chair", "chair"), 0.85f);
  EXPECT_NEAR(cos1(e, "chairs", "chair"), 1.0f, 1e-6f);
  EXPECT_NEAR(cos1(e, "  Office   CHAIR ", "office chair"), 1.0f, 1e-6f);
  EXPECT_NEAR(cos1(e, "the chair", "chair"), 1.0f, 1e-6f);
  EXPECT_NEAR(cos1(e, "office_chair", "office chair"), 1.0f, 1e-6f);
}

TEST(HashTextEncoder, RejectsEmptyTextAndBadConfig) {
  HashTextEncoder e;
  EXPECT_THROW(e.encode({"   "}), InputError);
  EXPECT_EQ(e.encode({"the"}).rows(), 1u);  // only stop words: still encodable
  HashTextEncoderConfig bad;
  bad.shared = 1.0;
  EXPECT_THROW(HashTextEncoder{bad}, InputError);
}

// A small table: four orthogonal-ish rows.
TableTextEncoder smallTable(TableTextEncoderOptions options = {}) {
  FeatureMatrix rows(5, 4, 0.0f);
  for (std::size_t i = 0; i < 4; ++i) rows.row(i)[i] = 2.0f;  // normalised by the encoder
  rows.row(4)[0] = rows.row(4)[1] = 1.0f;
  return TableTextEncoder({"chair", "office chair", "box", "shelf", "trash can"}, rows, options);
}

TEST(TableTextEncoder, LooksUpNamesCaseSpacePluralInsensitive) {
  const auto t = smallTable();
  EXPECT_EQ(t.dim(), 4u);
  EXPECT_EQ(t.find("chair"), 0u);
  EXPECT_EQ(t.find("  Office   Chair "), 1u);
  EXPECT_EQ(t.find("office-chairs"), 1u);
  EXPECT_EQ(t.find("chairs"), 0u);
  EXPECT_EQ(t.find("boxes"), 2u);
  EXPECT_EQ(t.find("shelves"), 3u);
  EXPECT_EQ(t.find("Trash_Cans"), 4u);
  EXPECT_EQ(t.find("garbage can"), 4u);  // built-in alias
  EXPECT_FALSE(t.find("table").has_value());
  const auto f = t.encode({"Chairs", "trash can"});
  EXPECT_FLOAT_EQ(f.row(0)[0], 1.0f);
  EXPECT_NEAR(f.row(1)[0], std::sqrt(0.5f), 1e-6f);
  EXPECT_EQ(t.knownTexts().size(), 5u);
}

TEST(TableTextEncoder, UnknownTextIsAnErrorByDefault) {
  const auto t = smallTable();
  try {
    t.encode({"chair", "table"});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'table' is not one of its 5 class names"));
  }
  EXPECT_THROW(t.encode({"a brown chair"}), InputError);
}

TEST(TableTextEncoder, KnownPhrasesFallbackUsesLongestClassNames) {
  TableTextEncoderOptions o;
  o.unknown = UnknownText::KnownPhrases;
  const auto t = smallTable(o);
  const auto f = t.encode({"a black leather office chair", "a chair next to two boxes"});
  EXPECT_FLOAT_EQ(f.row(0)[1], 1.0f);  // "office chair", not "chair"
  EXPECT_NEAR(f.row(1)[0], std::sqrt(0.5f), 1e-6f);
  EXPECT_NEAR(f.row(1)[2], std::sqrt(0.5f), 1e-6f);
  try {
    t.encode({"a red thing"});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("contains none of its class names"));
  }
}

TEST(TableTextEncoder, AliasesAndInvalidTables) {
  TableTextEncoderOptions o;
  o.aliases["seat thing"] = "Chair";
  EXPECT_EQ(smallTable(o).find("seat things"), 0u);
  o.aliases["x"] = "nothing";
  EXPECT_THROW(smallTable(o), InputError);
  TableTextEncoderOptions plain;
  plain.builtin_aliases = false;
  EXPECT_FALSE(smallTable(plain).find("garbage can").has_value());
  FeatureMatrix two(2, 3, 1.0f);
  EXPECT_THROW(TableTextEncoder({"a", "A "}, two), InputError);  // same name twice
  EXPECT_THROW(TableTextEncoder({"a"}, two), InputError);        // count mismatch
  FeatureMatrix zero(1, 3, 0.0f);
  EXPECT_THROW(TableTextEncoder({"a"}, zero), InputError);
}

TEST(TableTextEncoder, LoadsNpyWithTsvOrPlainNames) {
  testing::TempDir dir;
  const std::vector<float> v{1, 0, 0, 1, 1, 1};
  writeNpy(dir / "t.npy", NpyArray::float16From(v, {3, 2}));
  {
    std::ofstream tsv(dir / "c.tsv");
    tsv << "index\tid\tname\n2\t30\tlamp\n0\t10\tchair\n1\t20\ttable\n";
    std::ofstream txt(dir / "c.txt");
    txt << "chair\ntable\nlamp\n";
    std::ofstream short_tsv(dir / "short.tsv");
    short_tsv << "index\tname\n0\tchair\n";
    std::ofstream no_name(dir / "noname.tsv");
    no_name << "index\tlabel\n0\tchair\n";
  }
  for (const char* names : {"c.tsv", "c.txt"}) {
    const auto t = TableTextEncoder::load(dir / "t.npy", dir / names);
    EXPECT_EQ(t.names(), (std::vector<std::string>{"chair", "table", "lamp"})) << names;
    EXPECT_EQ(t.name(), "table:t");
    EXPECT_NEAR(t.encode({"lamp"}).row(0)[0], std::sqrt(0.5f), 1e-3f);
  }
  try {
    TableTextEncoder::load(dir / "t.npy", dir / "short.tsv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("1 class names but"));
  }
  EXPECT_THROW(TableTextEncoder::load(dir / "t.npy", dir / "noname.tsv"), InputError);
  EXPECT_THROW(TableTextEncoder::load(dir / "missing.npy", dir / "c.tsv"), InputError);
}

TEST(TableTextEncoder, RealClipTableHasClipGeometry) {
  OG_REQUIRE_DATA("clip/scannet200_text_features_vitb.npy");
  OG_REQUIRE_DATA("scannet-meta/scannet200_classes.tsv");
  const auto t = TableTextEncoder::clipScanNet200(testing::dataDir());
  ASSERT_EQ(t.names().size(), 200u);
  EXPECT_EQ(t.dim(), 512u);
  EXPECT_EQ(t.names()[1], "chair");
  const auto sim = t.rows().dotMatrix(t.rows());
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < 200; ++i)
    for (std::size_t j = i + 1; j < 200; ++j) {
      sum += sim[i * 200 + j];
      ++n;
    }
  const double mean = sum / static_cast<double>(n);
  std::printf("[ measured ] CLIP table mean cross-class cosine %.4f\n", mean);
  EXPECT_NEAR(mean, 0.77, 0.02);
  // chair's nearest classes include armchair and office chair
  const std::size_t chair = *t.find("chairs");
  std::vector<std::size_t> order(200);
  for (std::size_t i = 0; i < 200; ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](auto a, auto b) { return sim[chair * 200 + a] > sim[chair * 200 + b]; });
  EXPECT_EQ(order[0], chair);
  std::vector<std::string> nearest;
  for (std::size_t k = 1; k <= 5; ++k) nearest.push_back(t.names()[order[k]]);
  EXPECT_THAT(nearest, ::testing::IsSupersetOf({"armchair", "office chair"}));
  // How close the oracle's confusion candidates (top-3 neighbours) are, over all classes.
  double top1 = 0, top3 = 0;
  for (std::size_t i = 0; i < 200; ++i) {
    std::vector<float> row(sim.begin() + static_cast<std::ptrdiff_t>(i * 200),
                           sim.begin() + static_cast<std::ptrdiff_t>(i * 200 + 200));
    row[i] = -2.0f;
    std::sort(row.begin(), row.end(), std::greater<>());
    top1 += row[0] / 200.0;
    top3 += (row[0] + row[1] + row[2]) / 600.0;
  }
  std::printf("[ measured ] CLIP table nearest-class cosine %.4f, mean of top-3 %.4f\n", top1, top3);
  EXPECT_GT(top3, 0.85);
  EXPECT_THROW(t.encode({"a brown wooden chair"}), InputError);
  EXPECT_EQ(t.find("sofa"), t.find("couch"));

  auto chosen = makeTextEncoder(TextEncoderKind::Auto, testing::dataDir());
  EXPECT_EQ(chosen->name(), "table:scannet200_text_features_vitb");
  EXPECT_NEAR(dot(chosen->encode({"a brown wooden chair"}).row(0), t.encode({"chair"}).row(0)),
              1.0f, 1e-5f);
}

TEST(DefaultTextEncoder, ChoiceIsExplicit) {
  testing::TempDir empty;
  EXPECT_EQ(makeTextEncoder(TextEncoderKind::Auto, empty.path())->name(), "hash-512");
  EXPECT_EQ(makeTextEncoder(TextEncoderKind::Hash, testing::dataDir())->name(), "hash-512");
  EXPECT_THROW(makeTextEncoder(TextEncoderKind::ClipTable, empty.path()), InputError);
  EXPECT_EQ(parseTextEncoderKind("Table"), TextEncoderKind::ClipTable);
  EXPECT_EQ(parseTextEncoderKind("hash"), TextEncoderKind::Hash);
  EXPECT_THROW(parseTextEncoderKind("clip-vit-h"), InputError);
}

// What commands print beside the encoder's name: why it was chosen, and how to get the table.
TEST(DefaultTextEncoder, ReasonSaysWhyAndWhereItLooked) {
  testing::TempDir empty;
  const std::string missing = textEncoderReason(TextEncoderKind::Auto, empty.path());
  EXPECT_THAT(missing, ::testing::HasSubstr("no CLIP table under " + empty.path().string()));
  EXPECT_THAT(missing, ::testing::HasSubstr("the hash encoder"));
  EXPECT_THAT(missing, ::testing::HasSubstr("--data DIR or $OG_DATA_DIR"));
  EXPECT_EQ(textEncoderReason(TextEncoderKind::Hash, empty.path()), "asked for");
  OG_REQUIRE_DATA("clip/scannet200_text_features_vitb.npy");
  EXPECT_EQ(textEncoderReason(TextEncoderKind::Auto, testing::dataDir()),
            "the CLIP table under " + testing::dataDir().string());
}

// Recorded names resolve through the registry; a program's own encoder joins it.
TEST(DefaultTextEncoder, RecordedNamesComeFromTheRegistry) {
  EXPECT_EQ(makeTextEncoderNamed("hash-64", {})->dim(), 64u);
  EXPECT_EQ(makeTextEncoderNamed("hash", {})->name(), "hash-512");
  EXPECT_THAT(testing::inputErrorOf([] { makeTextEncoderNamed("hash-x", {}); }),
              ::testing::HasSubstr("'hash-x'"));
  EXPECT_THAT(testing::inputErrorOf([] { makeTextEncoderNamed("table:other", {}); }),
              ::testing::HasSubstr("table:scannet200_text_features_vitb"));
  EXPECT_EQ(testing::inputErrorOf([] { makeTextEncoderNamed("bert", {}); }),
            "unknown text encoder 'bert' (this program has hash-<dim>, "
            "table:scannet200_text_features_vitb, torchscript:<model dir>)");
  textEncoders().add({"tiny", '-', "tiny-<dim>", [](const std::string& dim, const std::filesystem::path&) {
                        HashTextEncoderConfig c;
                        c.dim = std::stoul(dim);
                        return std::unique_ptr<TextEncoder>(std::make_unique<HashTextEncoder>(c));
                      }});
  EXPECT_EQ(makeTextEncoderNamed("tiny-8", {})->dim(), 8u);
}

}  // namespace
}  // namespace og

// The lookup order of the shared data folder: $OG_DATA_DIR first, else (no installed copy beside
// a test executable) the folder the library was built with.
TEST(DefaultDataDir, EnvironmentFirstThenTheBuildsFolder) {
  const char* saved = std::getenv("OG_DATA_DIR");
  const std::string restore = saved ? saved : "";
  ::setenv("OG_DATA_DIR", "/somewhere/data", 1);
  EXPECT_EQ(og::defaultDataDir(), std::filesystem::path("/somewhere/data"));
  ::setenv("OG_DATA_DIR", "", 1);  // empty counts as unset
  EXPECT_EQ(og::defaultDataDir(), std::filesystem::path(OG_DATA_DIR));
  ::unsetenv("OG_DATA_DIR");
  EXPECT_EQ(og::defaultDataDir(), std::filesystem::path(OG_DATA_DIR));
  if (saved) ::setenv("OG_DATA_DIR", restore.c_str(), 1);
}
