#include "og/io/class_tables.hpp"

#include <gtest/gtest.h>

#include <set>

namespace og {
namespace {

TEST(ClassTables, ListsHaveTheBenchmarkSizesAndUniqueIds) {
  EXPECT_EQ(nyu40Classes().size(), 40u);
  EXPECT_EQ(scanNet20Classes().size(), 20u);
  EXPECT_EQ(scanNet200Classes().size(), 200u);
  EXPECT_EQ(replicaClassNames().size(), 102u);
  std::set<std::uint32_t> ids;
  for (const auto& c : scanNet200Classes()) EXPECT_TRUE(ids.insert(c.id).second) << c.id;
}

TEST(ClassTables, Nyu40IdsAreOneToFortyAndNamesLookUp) {
  for (std::uint32_t i = 0; i < nyu40Classes().size(); ++i) {
    EXPECT_EQ(nyu40Classes()[i].id, i + 1);
    EXPECT_EQ(nyu40ClassName(i + 1), nyu40Classes()[i].name);
  }
  EXPECT_EQ(nyu40ClassName(24), "refridgerator");  // NYU40's own spelling
  EXPECT_EQ(nyu40ClassName(40), "otherprop");
  EXPECT_EQ(nyu40ClassName(0), "");
  EXPECT_EQ(nyu40ClassName(41), "");
}

TEST(ClassTables, ScanNet20IsNyu40ClassesUnderTheirNyu40Ids) {
  for (const auto& c : scanNet20Classes()) {
    // ScanNet20 spells NYU40's refridgerator correctly; every other name is NYU40's.
    if (c.id == 24)
      EXPECT_EQ(c.name, "refrigerator");
    else
      EXPECT_EQ(c.name, nyu40ClassName(c.id)) << c.id;
  }
}

}  // namespace
}  // namespace og
