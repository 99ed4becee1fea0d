#include "og/synth/classes.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "og/io/class_tables.hpp"

namespace og {
namespace {

TEST(SynthClasses, AgreeWithTheCompiledBenchmarkTables) {
  for (const SynthClass& c : synthClasses()) {
    EXPECT_EQ(c.nyu40_name, nyu40ClassName(c.nyu40_id)) << c.name;
    EXPECT_FALSE(c.nyu40_name.empty()) << c.name;
    bool in_scannet200 = false;
    for (const auto& s : scanNet200Classes())
      if (s.id == c.scannet200_id) {
        in_scannet200 = true;
        EXPECT_EQ(s.name, c.name) << c.scannet200_id;
      }
    EXPECT_TRUE(in_scannet200) << c.name;
  }
}

TEST(SynthClasses, EveryNyu40ClassMapsToASynthClass) {
  std::set<std::string> mapped;
  for (const auto& n : nyu40Classes()) {
    const auto c = classForNyu40(n.id);
    ASSERT_TRUE(c.has_value()) << n.name;
    EXPECT_EQ(c->nyu40_id, n.id) << n.name;
    mapped.insert(std::string(c->name));
  }
  EXPECT_EQ(classForNyu40(6)->name, "couch");
  EXPECT_EQ(classForNyu40(40)->name, "object");
  EXPECT_FALSE(classForNyu40(0).has_value());
  EXPECT_FALSE(classForNyu40(41).has_value());
  EXPECT_EQ(mapped.size(), 40u);
}

}  // namespace
}  // namespace og
