// The two supervoxel methods on the simulator's frames: the organised one
// gives PCL's supervoxels and features bit for bit (the kitchen, a generated
// scene with objects of the held-out kinds, and a frame where voxels seed
// several supervoxels and stay shared to the end of the flow), so a run
// learns the same with either. The real frames' side of it:
// OrganisedSupervoxels.MatchPclsQualityOnTheMosdFrames.

#include <string>

#include <gtest/gtest.h>

#include "engine/explore/experiment_config.h"
#include "engine/explore/perception_pipeline.h"
#include "engine/perception/internal/organised_voxels.h"
#include "engine/perception/internal/vccs_flow.h"
#include "engine/perception/internal/vccs_seeds.h"
#include "engine/perception/internal/voxel_normals.h"
#include "engine/perception/workspace.h"
#include "robot/sim/scene_generator.h"
#include "sim_fixtures.h"
#include "tests/engine/perception/segmentation_invariants.h"

namespace affmap::robot::sim {
namespace {

using engine::explore::Scene;
using engine::perception::SupervoxelMethod;

engine::explore::PerceptionOptions preset_perception() {
  return engine::explore::load_experiment(std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments/push.json")
      .perception;
}

void expect_the_same_scene(const core::Observation& view) {
  ASSERT_GT(view.cloud.width, 1u);  // organised: the method applies
  engine::explore::PerceptionOptions pcl = preset_perception();
  pcl.supervoxels.method = SupervoxelMethod::pcl;
  engine::explore::PerceptionOptions organised = pcl;
  organised.supervoxels.method = SupervoxelMethod::organised;
  const Scene a = engine::explore::make_describer(pcl)(view);
  const Scene b = engine::explore::make_describer(organised)(view);
  ASSERT_GT(a.size(), 100u);
  engine::perception::testing::expect_identical(a.segmentation, b.segmentation);
  ASSERT_EQ(a.features.rows(), b.features.rows());
  ASSERT_EQ(a.features.cols(), b.features.cols());
  for (Eigen::Index s = 0; s < a.features.cols(); ++s) {
    ASSERT_TRUE(a.features.col(s) == b.features.col(s)) << "features of supervoxel " << s;
  }
}

TEST(SupervoxelMethodsOnTheSimulator, TheOrganisedOnesArePclsBitForBitOnTheKitchen) {
  for (const std::uint64_t seed : {1u, 5u}) {
    SCOPED_TRACE("sensor seed " + std::to_string(seed));
    SimOptions options;
    options.seed = seed;
    SimRobot robot(testing::kitchen(), options);
    expect_the_same_scene(robot.observe());
  }
}

TEST(SupervoxelMethodsOnTheSimulator, TheOrganisedOnesArePclsBitForBitOnAGeneratedScene) {
  const GeneratedScene generated = generate_scene("novel", 1004);
  SimOptions options;
  options.seed = 2;
  SimRobot robot(generated.scene, options);
  expect_the_same_scene(robot.observe());
}

// In PCL a voxel nearest the centres of two seed cells seeds both
// supervoxels: the later owns it, the earlier keeps it in its voxel set (and
// its centroid) until it takes it back, and lists it among its voxels if it
// never does. On this frame several do not.
TEST(SupervoxelMethodsOnTheSimulator, TheOrganisedOnesArePclsBitForBitWhereVoxelsSeedTwoSupervoxels) {
  SimOptions options;
  options.seed = 2;
  SimRobot robot(generate_scene("tuning", 1).scene, options);
  core::Observation view = robot.observe();
  const engine::explore::PerceptionOptions perception = preset_perception();
  namespace internal = engine::perception::internal;
  internal::OrganisedVoxels voxels;
  ASSERT_TRUE(internal::voxelise(engine::perception::crop(view.cloud, perception.workspace),
                                 perception.supervoxels.voxel_resolution, false, voxels));
  internal::voxel_normals(voxels, 1);
  const auto seeds = internal::select_seeds(voxels, perception.supervoxels.voxel_resolution,
                                            perception.supervoxels.seed_resolution);
  std::size_t held = 0;
  for (const auto& list : internal::flow(voxels, seeds, perception.supervoxels).held) held += list.size();
  ASSERT_GT(held, 0u) << "the frame no longer has a voxel shared to the end: pick another";
  expect_the_same_scene(view);
}

}  // namespace
}  // namespace affmap::robot::sim
