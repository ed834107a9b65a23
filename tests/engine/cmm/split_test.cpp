#include "engine/cmm/split.h"

#include <gtest/gtest.h>

#include "synthetic.h"

namespace affmap::engine::cmm {
namespace {

using testing::point;

std::vector<const core::Feature*> pointers(const std::vector<core::Feature>& f) {
  std::vector<const core::Feature*> out;
  for (const auto& x : f) out.push_back(&x);
  return out;
}

TEST(SplitByNearestNeighbours, TwoClustersGiveTwoGroups) {
  const std::vector<core::Feature> f = {point({0, 0}),  point({10, 0}), point({0.1f, 0}),
                                        point({10.2f, 0}), point({0, 0.2f}), point({10, 0.1f})};
  const auto groups = split_by_nearest_neighbours(pointers(f));
  ASSERT_TRUE(groups);
  EXPECT_EQ(groups->first, (std::vector<std::size_t>{0, 2, 4}));
  EXPECT_EQ(groups->second, (std::vector<std::size_t>{1, 3, 5}));
}

TEST(SplitByNearestNeighbours, MoreGroupsMergeClosestFirst) {
  // Three pairs at x = 0, 3 and 20: the pairs at 0 and 3 are closest.
  const std::vector<core::Feature> f = {point({0}),  point({20}),   point({3}),
                                        point({0.5f}), point({20.5f}), point({3.5f})};
  const auto groups = split_by_nearest_neighbours(pointers(f));
  ASSERT_TRUE(groups);
  EXPECT_EQ(groups->first, (std::vector<std::size_t>{0, 2, 3, 5}));
  EXPECT_EQ(groups->second, (std::vector<std::size_t>{1, 4}));
}

TEST(SplitByNearestNeighbours, AConnectedGraphCancelsTheSplit) {
  // Growing gaps: every point's nearest neighbour is its left one.
  const std::vector<core::Feature> f = {point({0}), point({1}), point({3}), point({7}), point({15})};
  EXPECT_FALSE(split_by_nearest_neighbours(pointers(f)));
  const std::vector<core::Feature> two = {point({0}), point({5})};
  EXPECT_FALSE(split_by_nearest_neighbours(pointers(two)));
}

}  // namespace
}  // namespace affmap::engine::cmm
