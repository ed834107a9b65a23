#include "engine/explore/perception_pipeline.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/perception/cloud_io.h"

namespace affmap::engine::explore {
namespace {

TEST(PerceptionOptions, SectionsAreParsedAndTheFpfhRadiusFollowsTheSeed) {
  const PerceptionOptions o = perception_from_json(
      nlohmann::json::parse(R"({"supervoxels": {"seed_resolution": 0.06}})"));
  EXPECT_FLOAT_EQ(o.supervoxels.seed_resolution, 0.06f);
  EXPECT_FLOAT_EQ(o.features.fpfh_radius, 0.06f);
  const PerceptionOptions given = perception_from_json(nlohmann::json::parse(
      R"({"supervoxels": {"seed_resolution": 0.06}, "features": {"fpfh_radius": 0.04}})"));
  EXPECT_FLOAT_EQ(given.features.fpfh_radius, 0.04f);
  try {
    perception_from_json({{"supervoxel", {}}});
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "unknown key perception.supervoxel (expected workspace, supervoxels, features)");
  }
  try {
    perception_from_json({{"supervoxels", {{"min_voxels", "six"}}}});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("perception.supervoxels: ", 0), 0u) << e.what();
  }
}

TEST(PerceptionPipeline, DescribesARealSceneWithIndicesOfTheObservedCloud) {
  const std::string path = std::string(AFFMAP_SHARED_DATA_DIR) + "/mosd/learn33.pcd";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared data at " << path;
  core::Observation observation;
  observation.cloud = perception::load_cloud(path);
  const std::size_t points = observation.cloud.size();
  PerceptionOptions options;
  options.workspace.max.z() = 1.6f;
  const Scene scene = make_describer(options)(observation);
  EXPECT_EQ(scene.observation.cloud.size(), points);  // crop keeps size and order
  ASSERT_GT(scene.size(), 50u);
  EXPECT_EQ(scene.features.rows(), 48);
  EXPECT_EQ(static_cast<std::size_t>(scene.features.cols()), scene.size());
  for (const core::Segment& s : scene.segmentation.segments) {
    for (std::uint32_t i : s.point_indices) {
      ASSERT_LT(i, points);
      ASSERT_TRUE(scene.observation.cloud.points[i].valid());
      ASSERT_LE(scene.observation.cloud.points[i].z, 1.6f);
    }
  }
  EXPECT_TRUE(scene.features.allFinite());
}

}  // namespace
}  // namespace affmap::engine::explore
