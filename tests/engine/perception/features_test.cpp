#include "engine/perception/features.h"

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/perception/cloud_io.h"
#include "engine/perception/reference_features.h"
#include "engine/perception/supervoxels.h"
#include "tests/engine/perception/real_data.h"
#include "tests/support/error_message.h"

namespace affmap::engine::perception {
namespace {

using affmap::testing::message_of;

using testing::real_data;


/// A 30 × 30 cm plane at 1 m, 2 mm grid, with a hemisphere (r 6 cm) bulging
/// toward the camera in its middle. Colours: plane grey, sphere red.
core::Cloud plane_with_dome() {
  core::Cloud c;
  for (int i = 0; i < 150; ++i) {
    for (int j = 0; j < 150; ++j) {
      core::Point p;
      p.x = -0.15f + 0.002f * i;
      p.y = -0.15f + 0.002f * j;
      const float r2 = p.x * p.x + p.y * p.y;
      const bool dome = r2 < 0.06f * 0.06f;
      p.z = dome ? 1.0f - std::sqrt(0.06f * 0.06f - r2) : 1.0f;
      p.r = dome ? 230 : 128;
      p.g = dome ? 10 : 128;
      p.b = dome ? 10 : 128;
      c.points.push_back(p);
    }
  }
  c.width = static_cast<std::uint32_t>(c.points.size());
  return c;
}

TEST(FeatureOptions, DefaultsValidateAndBadValuesAreNamed) {
  FeatureOptions o;
  EXPECT_FLOAT_EQ(o.fpfh_radius, 0.05f);
  EXPECT_NO_THROW(o.validate());
  o.fpfh_radius = 0;
  EXPECT_EQ(message_of([&] { o.validate(); }), "feature option fpfh_radius must be in [0.005, 1], got 0");
  o = FeatureOptions{};
  o.threads = 0;
  EXPECT_EQ(message_of([&] { o.validate(); }), "feature option threads must be in [1, 64], got 0");
  EXPECT_EQ(message_of([] { feature_options_from_json({{"radius", 1}}); }),
            "unknown feature option \"radius\" (expected fpfh_radius, threads)");
  EXPECT_FLOAT_EQ(feature_options_from_json({{"fpfh_radius", 0.03}}).fpfh_radius, 0.03f);
}

TEST(Features, LabHistogramBinsAndNormalisation) {
  core::Cloud c;
  core::Point white, red;
  white.r = white.g = white.b = 255;
  red.r = 255;
  c.points = {white, white, white, red};
  c.width = 4;
  const Eigen::VectorXf h = lab_histogram(c, {});
  ASSERT_EQ(h.size(), 15);
  // L: white 100 → bin 4, red 53.2 → bin 2.
  EXPECT_FLOAT_EQ(h[4], 0.75f);
  EXPECT_FLOAT_EQ(h[2], 0.25f);
  // a: white 0 → bin 2 ((0+128)/51), red 80.1 → bin 4.
  EXPECT_FLOAT_EQ(h[5 + 2], 0.75f);
  EXPECT_FLOAT_EQ(h[5 + 4], 0.25f);
  // b: white 0 → bin 2, red 67.2 → bin 3.
  EXPECT_FLOAT_EQ(h[10 + 2], 0.75f);
  EXPECT_FLOAT_EQ(h[10 + 3], 0.25f);
  EXPECT_FLOAT_EQ(lab_histogram(c, {3}).segment(0, 5).sum(), 1.0f);
  EXPECT_FLOAT_EQ(lab_histogram(c, {3})[2], 1.0f);
}

TEST(Features, LayoutSumsAndRanges) {
  const core::Cloud c = plane_with_dome();
  const core::Segmentation s = segment(c, SupervoxelOptions{});
  const Eigen::MatrixXf f = describe(c, s, FeatureOptions{});
  ASSERT_EQ(f.rows(), 48);
  ASSERT_EQ(static_cast<std::size_t>(f.cols()), s.segments.size());
  for (Eigen::Index i = 0; i < f.cols(); ++i) {
    for (int block = 0; block < 3; ++block) {
      EXPECT_NEAR(f.col(i).segment(5 * block, 5).sum(), 1.0f, 1e-5f);
      EXPECT_NEAR(f.col(i).segment(15 + 11 * block, 11).sum(), 1.0f, 1e-4f);
    }
    EXPECT_GE(f.col(i).minCoeff(), 0.0f);
    EXPECT_LE(f.col(i).maxCoeff(), 1.0f);
  }
}

TEST(Features, FpfhSeparatesTheDomeFromThePlane) {
  const core::Cloud c = plane_with_dome();
  const core::Segmentation s = segment(c, SupervoxelOptions{});
  const Eigen::MatrixXf f = describe(c, s, FeatureOptions{});
  // Mean FPFH of supervoxels well inside the plane and on the dome's top.
  Eigen::VectorXf plane = Eigen::VectorXf::Zero(33), dome = plane;
  int n_plane = 0, n_dome = 0;
  for (const core::Segment& seg : s.segments) {
    const float r = seg.centroid.head<2>().norm();
    const auto col = f.col(seg.id).segment(15, 33);
    if (r > 0.12f) plane += col, ++n_plane;
    if (r < 0.03f) dome += col, ++n_dome;
  }
  ASSERT_GT(n_plane, 0);
  ASSERT_GT(n_dome, 0);
  plane /= static_cast<float>(n_plane);
  dome /= static_cast<float>(n_dome);
  // f3 = n1 · (p2 − p1)/|p2 − p1| (rows 15+22..15+32, 11 bins over [−1, 1]):
  // 0 for every pair on a plane (the middle bin), spread on a sphere.
  EXPECT_GT(plane[22 + 5], 0.9f);
  EXPECT_LT(dome[22 + 5], 0.6f);
  EXPECT_GT((plane - dome).norm(), 0.3f);
}

TEST(Features, LocalFpfhAgreesWithPclsWholeCloudRouteAwayFromEdges) {
  // On the flat part of the plane both routes see the same neighbourhood and
  // (nearly) the same normals, so the FPFHs must match closely; describe()
  // differs only in searching locally and in reusing the VCCS normals.
  const core::Cloud c = plane_with_dome();
  const core::Segmentation s = segment(c, SupervoxelOptions{});
  const Eigen::MatrixXf local = describe(c, s, FeatureOptions{});
  const Eigen::MatrixXf naive = describe_naive(c, s, FeatureOptions{});
  int compared = 0;
  for (const core::Segment& seg : s.segments) {
    const float r = seg.centroid.head<2>().norm();
    if (r < 0.10f || std::abs(seg.centroid.x()) > 0.09f || std::abs(seg.centroid.y()) > 0.09f) continue;
    ++compared;
    EXPECT_EQ(local.col(seg.id).head(15), naive.col(seg.id).head(15));
    const float l1 = (local.col(seg.id).tail(33) - naive.col(seg.id).tail(33)).cwiseAbs().sum();
    EXPECT_LT(l1, 0.3f) << "segment " << seg.id << " (of a total mass of 3)";
  }
  EXPECT_GT(compared, 2);
}

TEST(Features, ResultDoesNotDependOnTheThreadCount) {
  const core::Cloud c = plane_with_dome();
  const core::Segmentation s = segment(c, SupervoxelOptions{});
  FeatureOptions one;
  one.threads = 1;
  FeatureOptions three;
  three.threads = 3;
  EXPECT_EQ(describe(c, s, one), describe(c, s, three));
}

TEST(Features, SegmentationThatDoesNotFitIsRejected) {
  const core::Cloud c = plane_with_dome();
  core::Segmentation s = segment(c, SupervoxelOptions{});
  core::Segmentation no_normals = s;
  no_normals.voxel_normals.clear();
  EXPECT_EQ(message_of([&] { describe(c, no_normals, FeatureOptions{}); }),
            "segmentation has 0 voxel normals for " + std::to_string(s.voxels.size()) +
                " voxels; describe() needs VCCS normals");
  s.segments[0].point_indices.push_back(static_cast<std::uint32_t>(c.size()));
  EXPECT_EQ(message_of([&] { describe(c, s, FeatureOptions{}); }),
            "segment 0 has point index " + std::to_string(c.size()) + " but the cloud has " +
                std::to_string(c.size()) + " points");
}

TEST(Features, MosdObjectsAndTableDifferInColour) {
  AFFMAP_REQUIRE_REAL_DATA();
  const core::Cloud c = load_cloud(real_data("mosd/learn6.pcd"));
  const core::Segmentation s = segment(c, SupervoxelOptions{});
  const Eigen::MatrixXf f = describe(c, s, FeatureOptions{});
  EXPECT_TRUE(f.allFinite());
  EXPECT_EQ(f, describe(c, s, FeatureOptions{}));
  // Mean Lab histograms of table and object supervoxels (majority label).
  Eigen::VectorXf table = Eigen::VectorXf::Zero(15), object = table;
  int nt = 0, no = 0;
  for (const core::Segment& seg : s.segments) {
    std::size_t objects = 0;
    for (std::uint32_t i : seg.point_indices) objects += c.labels[i] >= 10;
    const auto lab = f.col(seg.id).head(15);
    if (objects * 10 > seg.point_indices.size() * 9) object += lab, ++no;
    if (objects == 0) table += lab, ++nt;
  }
  ASSERT_GT(no, 5);
  ASSERT_GT(nt, 100);
  EXPECT_GT((table / nt - object / no).norm(), 0.2f);
}

}  // namespace
}  // namespace affmap::engine::perception
