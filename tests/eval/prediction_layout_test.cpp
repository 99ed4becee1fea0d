#include <gtest/gtest.h>

#include <filesystem>

#include "og/core/error.hpp"
#include "og/eval/prediction_layout.hpp"
#include "testing.hpp"

namespace fs = std::filesystem;

namespace og {
namespace {

std::vector<InstancePrediction> sample() {
  return {{VertexSet::fromUnsorted({3, 1, 4, 9}), 5, 0.5},
          {VertexSet::fromUnsorted({0, 49}), 1191, 0.123456789012345},
          {VertexSet{}, 2, 1e-7}};
}

TEST(PredictionLayout, RoundTripIsExact) {
  testing::TempDir dir;
  const auto preds = sample();
  writeInstancePredictions(dir.path(), "scene0011_00", preds, 50);
  EXPECT_EQ(testing::readFileBytes(dir / "scene0011_00.txt").substr(0, 35),
            "pred_mask/scene0011_00_0.txt 5 0.5\n");
  const std::string mask = testing::readFileBytes(dir / "pred_mask/scene0011_00_1.txt");
  EXPECT_EQ(mask.size(), 100u);
  EXPECT_EQ(mask.substr(0, 4), "1\n0\n");
  EXPECT_EQ(mask.substr(96), "0\n1\n");

  const auto back = readInstancePredictions(dir / "scene0011_00.txt", 50);
  ASSERT_EQ(back.size(), preds.size());
  for (std::size_t i = 0; i < preds.size(); ++i) {
    EXPECT_EQ(back[i].vertices, preds[i].vertices) << i;
    EXPECT_EQ(back[i].class_id, preds[i].class_id) << i;
    EXPECT_EQ(back[i].confidence, preds[i].confidence) << i;
  }
  // Without a vertex count the first mask fixes it.
  EXPECT_EQ(readInstancePredictions(dir / "scene0011_00.txt").size(), 3u);
  EXPECT_EQ(predictionScenes(dir.path()), std::vector<std::string>{"scene0011_00"});
}

TEST(PredictionLayout, RewriteRemovesStaleMasksOfThatSceneOnly) {
  testing::TempDir dir;
  writeInstancePredictions(dir.path(), "a", sample(), 50);
  writeInstancePredictions(dir.path(), "b", sample(), 50);
  auto one = sample();
  one.resize(1);
  writeInstancePredictions(dir.path(), "a", one, 50);
  EXPECT_TRUE(fs::exists(dir / "pred_mask/a_0.txt"));
  EXPECT_FALSE(fs::exists(dir / "pred_mask/a_1.txt"));
  EXPECT_FALSE(fs::exists(dir / "pred_mask/a_2.txt"));
  EXPECT_TRUE(fs::exists(dir / "pred_mask/b_2.txt"));
  EXPECT_EQ(readInstancePredictions(dir / "a.txt", 50).size(), 1u);
  EXPECT_EQ(predictionScenes(dir.path()), (std::vector<std::string>{"a", "b"}));
  for (const auto& e : fs::recursive_directory_iterator(dir.path()))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST(PredictionLayout, WriterRejectsVerticesOutsideTheScene) {
  testing::TempDir dir;
  const auto msg = testing::inputErrorOf([&] { writeInstancePredictions(dir.path(), "s", sample(), 40); });
  EXPECT_NE(msg.find("vertex 49"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir / "s.txt"));
  EXPECT_THROW(writeInstancePredictions(dir.path(), "bad name", sample(), 50), InputError);
}

TEST(PredictionLayout, ReaderErrorsNameFileAndLine) {
  testing::TempDir dir;
  writeInstancePredictions(dir.path(), "s", sample(), 50);
  const auto write = [&](const std::string& text) { testing::writeFileBytes(dir / "t.txt", text); };
  const auto read = [&](std::size_t n = 50) { return readInstancePredictions(dir / "t.txt", n); };

  write("pred_mask/s_0.txt 5 0.5\npred_mask/missing.txt 5 0.5\n");
  auto msg = testing::inputErrorOf([&] { read(); });
  EXPECT_NE(msg.find("missing.txt"), std::string::npos) << msg;

  write("pred_mask/s_0.txt 5\n");
  msg = testing::inputErrorOf([&] { read(); });
  EXPECT_NE(msg.find("line 1"), std::string::npos) << msg;

  write("pred_mask/s_0.txt chair 0.5\n");
  EXPECT_THROW(read(), InputError);
  write("pred_mask/s_0.txt 5 nan\n");
  EXPECT_THROW(read(), InputError);
  write("/etc/passwd 5 0.5\n");
  EXPECT_THROW(read(), InputError);
  write("../outside.txt 5 0.5\n");
  msg = testing::inputErrorOf([&] { read(); });
  EXPECT_NE(msg.find("outside"), std::string::npos) << msg;

  write("pred_mask/s_0.txt 5 0.5\n");
  msg = testing::inputErrorOf([&] { read(60); });
  EXPECT_NE(msg.find("50 lines"), std::string::npos) << msg;
  EXPECT_NE(msg.find("60 vertices"), std::string::npos) << msg;

  testing::writeFileBytes(dir / "pred_mask/bad.txt", "0\n1\nx\n");
  write("pred_mask/bad.txt 5 0.5\n");
  EXPECT_THROW(read(3), InputError);

  // int(float(x)) as the evaluator reads class ids; blank lines are skipped.
  write("\npred_mask/s_0.txt 5.0 0.25\n\n");
  const auto ok = read();
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_EQ(ok[0].class_id, 5u);
  EXPECT_EQ(ok[0].confidence, 0.25);
  EXPECT_THROW(readInstancePredictions(dir / "none.txt"), InputError);
  EXPECT_THROW(predictionScenes(dir / "none"), InputError);
}

TEST(PredictionLayout, PaintingLetsLaterPredictionsWin) {
  const std::vector<InstancePrediction> preds{{VertexSet::fromUnsorted({0, 1, 2}), 4, 0.9},
                                              {VertexSet::fromUnsorted({2, 3}), 7, 0.1}};
  EXPECT_EQ(paintPredictions(preds, 5), (std::vector<std::int64_t>{4, 4, 7, 7, 0}));
}

}  // namespace
}  // namespace og
