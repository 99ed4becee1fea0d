#include "og/io/ground_truth.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "og/core/error.hpp"

namespace og {
namespace {

using Ids = std::vector<std::uint32_t>;
using Classes = std::map<std::uint32_t, std::uint32_t>;

TEST(MajorityClass, MostFrequentClassOfEachInstance) {
  const Ids inst{0, 1, 1, 1, 2, 2};
  const Ids sem{9, 5, 5, 7, 4, 3};
  EXPECT_EQ(majorityClassPerInstance(inst, sem), (Classes{{1, 5}, {2, 3}}));
}

TEST(MajorityClass, TiesGoToTheSmallestId) {
  const Ids inst{4, 4, 4, 4, 4, 7, 7};
  const Ids sem{8, 2, 8, 2, 9, 6, 1};
  EXPECT_EQ(majorityClassPerInstance(inst, sem), (Classes{{4, 2}, {7, 1}}));
}

TEST(MajorityClass, ClassZeroVotesAndInstanceZeroIsSkipped) {
  const Ids inst{1, 1, 1, 2, 2, 0, 0, 0};
  const Ids sem{0, 0, 3, 0, 5, 6, 6, 6};
  // Instance 1: class 0 wins 2–1; instance 2: 0 and 5 tie, 0 is smaller; nothing for 0.
  EXPECT_EQ(majorityClassPerInstance(inst, sem), (Classes{{1, 0}, {2, 0}}));
}

TEST(MajorityClass, EmptyInputGivesNoInstances) {
  EXPECT_TRUE(majorityClassPerInstance(Ids{}, Ids{}).empty());
  EXPECT_TRUE(majorityClassPerInstance(Ids{0, 0}, Ids{1, 2}).empty());
}

TEST(MajorityClass, OnlyCountedVerticesVote) {
  const Ids inst{1, 1, 1, 2, 3};
  const Ids sem{4, 4, 6, 5, 5};
  const std::vector<std::uint8_t> counted{0, 0, 1, 1, 0};
  // Instance 3 has no counted vertex: it is left out.
  EXPECT_EQ(majorityClassPerInstance(inst, sem, counted), (Classes{{1, 6}, {2, 5}}));
}

TEST(MajorityClass, SizeMismatchIsAnInputError) {
  EXPECT_THROW(majorityClassPerInstance(Ids{1, 1}, Ids{1}), InputError);
  EXPECT_THROW(majorityClassPerInstance(Ids{1, 1}, Ids{1, 1}, std::vector<std::uint8_t>{1}),
               InputError);
}

}  // namespace
}  // namespace og
