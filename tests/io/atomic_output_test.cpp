#include "og/io/atomic_output.hpp"

#include <gtest/gtest.h>

#include <ostream>
#include <stdexcept>

#include "og/core/error.hpp"
#include "testing.hpp"

namespace og {
namespace {

namespace fs = std::filesystem;

std::size_t entries(const fs::path& dir) {
  return static_cast<std::size_t>(
      std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

TEST(WriteFileAtomic, WritesAndReplaces) {
  testing::TempDir dir;
  const fs::path f = dir / "out.txt";
  writeFileAtomic(f, [](std::ostream& out) { out << "first"; });
  EXPECT_EQ(testing::readFileBytes(f), "first");
  writeFileAtomic(f, [](std::ostream& out) { out << "second, longer"; });
  EXPECT_EQ(testing::readFileBytes(f), "second, longer");
  EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(WriteFileAtomic, FailedWriteLeavesNothingBehind) {
  testing::TempDir dir;
  const fs::path f = dir / "out.txt";
  EXPECT_THROW(writeFileAtomic(f,
                               [](std::ostream& out) {
                                 out << "partial";
                                 throw std::runtime_error("boom");
                               }),
               std::runtime_error);
  EXPECT_EQ(entries(dir.path()), 0u);

  // An existing file survives a failed rewrite untouched.
  writeFileAtomic(f, [](std::ostream& out) { out << "good"; });
  EXPECT_THROW(writeFileAtomic(f,
                               [](std::ostream& out) {
                                 out << "bad";
                                 throw InputError(fs::path("x"), "bad input");
                               }),
               InputError);
  EXPECT_EQ(testing::readFileBytes(f), "good");
  EXPECT_EQ(entries(dir.path()), 1u);

  // A stream error reported by the writer counts as a failure.
  EXPECT_THROW(writeFileAtomic(f, [](std::ostream& out) { out.setstate(std::ios::badbit); }),
               InputError);
  EXPECT_EQ(testing::readFileBytes(f), "good");
  EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(WriteFileAtomic, ErrorsNameTheTarget) {
  testing::TempDir dir;
  const fs::path f = dir / "no-such-folder" / "out.txt";
  try {
    writeFileAtomic(f, [](std::ostream& out) { out << "x"; });
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), f);
    EXPECT_NE(std::string(e.what()).find("output folder does not exist"), std::string::npos);
  }
  // The target is an existing folder: the rename fails, the temporary is removed.
  fs::create_directory(dir / "taken");
  fs::create_directory(dir / "taken" / "child");
  EXPECT_THROW(writeFileAtomic(dir / "taken", [](std::ostream& out) { out << "x"; }), InputError);
  EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(AtomicDirectory, CommitMovesIntoPlace) {
  testing::TempDir dir;
  const fs::path target = dir / "sub" / "result";
  {
    AtomicDirectory out(target);
    EXPECT_EQ(out.target(), target);
    EXPECT_NE(out.path(), target);
    EXPECT_TRUE(fs::is_directory(out.path()));
    testing::writeFileBytes(out.path() / "a.txt", "A");
    EXPECT_FALSE(fs::exists(target));
    out.commit();
  }
  EXPECT_EQ(testing::readFileBytes(target / "a.txt"), "A");
  EXPECT_EQ(entries(dir / "sub"), 1u);
}

TEST(AtomicDirectory, UncommittedIsRemovedAndTargetKept) {
  testing::TempDir dir;
  const fs::path target = dir / "result";
  fs::create_directory(target);
  testing::writeFileBytes(target / "old.txt", "old");
  try {
    AtomicDirectory out(target);
    testing::writeFileBytes(out.path() / "new.txt", "new");
    throw std::runtime_error("stage failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(entries(dir.path()), 1u);
  EXPECT_EQ(testing::readFileBytes(target / "old.txt"), "old");

  // Committing replaces the old folder whole.
  {
    AtomicDirectory out(target);
    testing::writeFileBytes(out.path() / "new.txt", "new");
    out.commit();
  }
  EXPECT_FALSE(fs::exists(target / "old.txt"));
  EXPECT_EQ(testing::readFileBytes(target / "new.txt"), "new");
  EXPECT_EQ(entries(dir.path()), 1u);
}


TEST(CheckOutputFiles, NamesTheFirstBadDestinationAndSkipsEmptyOnes) {
  testing::TempDir dir;
  EXPECT_NO_THROW(checkOutputFiles({dir / "a.json", {}, dir / "b.ply"}));
  EXPECT_EQ(testing::inputErrorOf([&] { checkOutputFiles({dir / "missing/a.json"}); }),
            (dir / "missing/a.json").string() + ": output folder does not exist");
  EXPECT_EQ(testing::inputErrorOf([&] { checkOutputFiles({dir.path()}); }), dir.path().string() + ": is a folder");
  EXPECT_EQ(testing::inputErrorOf([&] { checkOutputFiles({dir / "a.glb", {}, dir / "a.glb"}); }),
            (dir / "a.glb").string() + ": named for two outputs");
  EXPECT_EQ(entries(dir.path()), 0u);  // a check writes nothing
}

}  // namespace
}  // namespace og
