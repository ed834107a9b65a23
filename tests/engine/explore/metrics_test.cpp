#include "engine/explore/metrics.h"

#include <gtest/gtest.h>

#include "engine/core/error.h"

namespace affmap::engine::explore {
namespace {

TEST(SoftQuality, HandComputedValues) {
  Eigen::VectorXd p(4);
  p << 0.9, 0.6, 0.2, 0.1;
  const std::vector<bool> truth = {true, false, true, false};
  const Quality q = soft_quality(p, truth);
  // tp = 0.9 + 0.2, fn = 0.1 + 0.8, fp = 0.6 + 0.1, tn = 0.4 + 0.9
  EXPECT_NEAR(q.counts.tp, 1.1, 1e-12);
  EXPECT_NEAR(q.counts.fn, 0.9, 1e-12);
  EXPECT_NEAR(q.counts.fp, 0.7, 1e-12);
  EXPECT_NEAR(q.counts.tn, 1.3, 1e-12);
  EXPECT_NEAR(*q.precision, 1.1 / 1.8, 1e-12);
  EXPECT_NEAR(*q.recall, 1.1 / 2.0, 1e-12);
  EXPECT_NEAR(*q.balanced_accuracy, 0.5 * (1.1 / 2.0 + 1.3 / 2.0), 1e-12);
}

TEST(SoftQuality, UndefinedValuesAreAbsentNotZero) {
  const Quality no_positives = soft_quality(Eigen::VectorXd::Constant(3, 0.2), {false, false, false});
  EXPECT_FALSE(no_positives.recall);
  EXPECT_FALSE(no_positives.balanced_accuracy);
  EXPECT_TRUE(no_positives.precision);
  EXPECT_DOUBLE_EQ(*no_positives.precision, 0.0);
  const Quality nothing_predicted = soft_quality(Eigen::VectorXd::Zero(2), {true, false});
  EXPECT_FALSE(nothing_predicted.precision);
  EXPECT_DOUBLE_EQ(*nothing_predicted.recall, 0.0);
  EXPECT_DOUBLE_EQ(*nothing_predicted.balanced_accuracy, 0.5);
  EXPECT_FALSE(soft_quality(Eigen::VectorXd(0), {}).precision);
}

TEST(SegmentTruth, MajorityOfPoints) {
  core::Segmentation s;
  s.segments.resize(2);
  s.segments[0].point_indices = {0, 1, 2};
  s.segments[1].point_indices = {3, 4};
  const std::vector<std::uint8_t> points = {1, 1, 0, 1, 0};
  EXPECT_EQ(segment_truth(s, points), (std::vector<bool>{true, false}));
  s.segments[1].point_indices.push_back(9);
  EXPECT_THROW(segment_truth(s, points), Error);
}

}  // namespace
}  // namespace affmap::engine::explore
