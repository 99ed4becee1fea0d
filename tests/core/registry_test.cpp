// Registry: names, arguments after a separator, replacement, and the error listing the names.
#include "og/core/registry.hpp"

#include <gtest/gtest.h>

#include "testing.hpp"

namespace og {
namespace {

using Numbers = Registry<int, int>;

Numbers numbers() {
  Numbers r("number");
  r.add({"one", 0, "", [](const std::string&, int base) { return base + 1; }});
  r.add({"n", ':', "n:K", [](const std::string& k, int base) { return base + std::stoi(k); }});
  r.add({"dim", '-', "dim-<d>", [](const std::string& d, int) { return d.empty() ? -1 : std::stoi(d); }});
  return r;
}

TEST(Registry, NamesAndArguments) {
  const Numbers r = numbers();
  EXPECT_EQ(r.make("one", 10), 11);
  EXPECT_EQ(r.make("n:5", 10), 15);
  EXPECT_EQ(r.make("dim-64", 0), 64);
  EXPECT_EQ(r.make("dim", 0), -1);  // the bare name: no argument
  std::string argument = "x";
  ASSERT_NE(r.find("n:a:b", &argument), nullptr);
  EXPECT_EQ(argument, "a:b");  // split at the name's own separator only
  EXPECT_FALSE(r.contains("one:2"));  // takes no argument
  EXPECT_FALSE(r.contains("n:"));     // an empty argument is no argument
  EXPECT_FALSE(r.contains("n-5"));    // the wrong separator
  EXPECT_FALSE(r.contains("none"));
  EXPECT_FALSE(r.contains(""));
}

TEST(Registry, UnknownSpecsListWhatThereIs) {
  const Numbers r = numbers();
  EXPECT_EQ(r.forms(), "one, n:K, dim-<d>");
  EXPECT_EQ(testing::inputErrorOf([&] { r.make("two", 0); }),
            "unknown number 'two' (this program has one, n:K, dim-<d>)");
}

TEST(Registry, ALaterEntryReplacesOneOfTheSameName) {
  Numbers r = numbers();
  r.add({"one", 0, "", [](const std::string&, int) { return 100; }});
  EXPECT_EQ(r.make("one", 10), 100);
  EXPECT_EQ(r.entries().size(), 3u);
  EXPECT_EQ(r.entries().front().name, "one");  // in its place
}

}  // namespace
}  // namespace og
