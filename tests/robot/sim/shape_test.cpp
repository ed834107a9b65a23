#include "robot/sim/shape.h"

#include <gtest/gtest.h>

namespace affmap::robot::sim {
namespace {

TEST(Shape, BoxIsHitOnTheNearFaceWithItsNormal) {
  const Shape box = Shape::box({0.2f, 0.4f, 0.6f});
  const Eigen::Vector3f origin(-1.0f, 0.0f, 0.0f);
  const float t = box.intersect(origin, Eigen::Vector3f(2.0f, 0.0f, 0.0f), 0.0f);
  EXPECT_NEAR(t, 0.45f, 1e-6f);  // direction of length 2: (1 - 0.1) / 2
  EXPECT_TRUE(box.normal_at(origin + t * Eigen::Vector3f(2, 0, 0)).isApprox(-Eigen::Vector3f::UnitX()));
  EXPECT_EQ(box.intersect(origin, Eigen::Vector3f(1.0f, 0.5f, 0.0f), 0.0f), Shape::kMiss);
  EXPECT_NEAR(box.signed_distance({0.3f, 0.0f, 0.0f}), 0.2f, 1e-6f);
  EXPECT_NEAR(box.signed_distance({0.0f, 0.0f, 0.0f}), -0.1f, 1e-6f);
}

TEST(Shape, CylinderIsHitOnItsSideAndItsCaps) {
  const Shape cylinder = Shape::cylinder(0.05f, 0.2f);
  EXPECT_NEAR(cylinder.intersect({-1, 0, 0}, {1, 0, 0}, 0.0f), 0.95f, 1e-6f);
  EXPECT_NEAR(cylinder.intersect({0.02f, 0, 1}, {0, 0, -1}, 0.0f), 0.9f, 1e-6f);
  EXPECT_EQ(cylinder.intersect({-1, 0, 0.2f}, {1, 0, 0}, 0.0f), Shape::kMiss);
  EXPECT_TRUE(cylinder.normal_at({0.0f, 0.05f, 0.0f}).isApprox(Eigen::Vector3f::UnitY()));
  EXPECT_TRUE(cylinder.normal_at({0.01f, 0.0f, 0.1f}).isApprox(Eigen::Vector3f::UnitZ()));
  EXPECT_NEAR(cylinder.signed_distance({0.0f, 0.15f, 0.0f}), 0.1f, 1e-6f);
  EXPECT_NEAR(cylinder.half_extents().z(), 0.1f, 1e-7f);
}

TEST(Shape, SphereIsHitAtItsRadius) {
  const Shape sphere = Shape::sphere(0.5f);
  EXPECT_NEAR(sphere.intersect({0, 0, -2}, {0, 0, 1}, 0.0f), 1.5f, 1e-6f);
  EXPECT_NEAR(sphere.intersect({0, 0, 0}, {0, 0, 1}, 0.0f), 0.5f, 1e-6f);  // from inside
  EXPECT_EQ(sphere.intersect({0, 1, -2}, {0, 0, 1}, 0.0f), Shape::kMiss);
  EXPECT_NEAR(sphere.signed_distance({0, 0, 1}), 0.5f, 1e-6f);
}

}  // namespace
}  // namespace affmap::robot::sim
