// The detector sweep (`affmap sim sweep`) from the scene as it loads and
// from a state a run left.

#include <gtest/gtest.h>

#include "engine/core/error.h"
#include "engine/explore/experiment_config.h"
#include "robot/sim/sim_robot.h"
#include "server/run/detector_sweep.h"
#include "tests/support/error_message.h"

namespace affmap::server {
namespace {

Eigen::Vector3f mean_target(const SweepResult& result) {
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  for (const SweepRow& row : result.rows) sum += row.target;
  return sum / static_cast<float>(result.rows.size());
}

TEST(DetectorSweep, StartsWhereTheStateItIsGivenLeftTheScene) {
  const engine::explore::ExperimentConfig config =
      engine::explore::load_experiment(std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments/push.json");
  // The kitchen's wooden_cube_2 (at 0.57, 0.02 on the table) pushed along +x.
  auto robot = robot::sim::make_sim_robot("kitchen", robot::sim::SimOptions{});
  robot->observe();
  const Eigen::Isometry3f camera_from_world = robot->world_from_camera().inverse();
  core::Action push;
  push.primitive = core::Primitive::push;
  push.target = camera_from_world * Eigen::Vector3f(0.5475f, 0.02f, 0.745f);
  push.normal = camera_from_world.linear() * Eigen::Vector3f(-1.0f, 0.0f, 0.0f);
  ASSERT_EQ(robot->execute(push).status, core::OutcomeStatus::executed);
  const robot::sim::Effect& effect = robot->last_effect();
  float moved_by = 0.0f;
  for (std::size_t k = 0; k < effect.moved.size(); ++k) {
    if (effect.moved[k] == "wooden_cube_2") moved_by = effect.moved_by[k].norm();
  }
  ASSERT_GT(moved_by, 0.03f);
  robot->observe();

  SweepOptions options;
  options.objects = {"wooden_cube_2"};
  options.per_object = 4;
  const SweepResult loaded = sweep_detector(config, config.seed, options);
  options.start_state = robot->state();
  const SweepResult pushed = sweep_detector(config, config.seed, options);
  ASSERT_FALSE(loaded.rows.empty());
  ASSERT_FALSE(pushed.rows.empty());
  EXPECT_FALSE(loaded.from_state);
  EXPECT_TRUE(pushed.from_state);
  // Its supervoxels are where the push left it, not where it stood.
  const Eigen::Isometry3f world_from_camera = robot->world_from_camera();
  const Eigen::Vector3f before = world_from_camera * mean_target(loaded);
  const Eigen::Vector3f after = world_from_camera * mean_target(pushed);
  EXPECT_LT((before.head<2>() - Eigen::Vector2f(0.57f, 0.02f)).norm(), 0.05f) << before.transpose();
  EXPECT_GT(after.x() - before.x(), 0.5f * moved_by) << before.transpose() << " → " << after.transpose();
  EXPECT_NE(sweep_table(pushed).find(" of the stored state's first frame's "), std::string::npos);

  // A state of another scene is refused, naming what does not match.
  nlohmann::json other = options.start_state;
  other["objects"][0] = "not_in_the_kitchen";
  options.start_state = other;
  const std::string refused = testing::message_of([&] { sweep_detector(config, config.seed, options); });
  EXPECT_NE(refused.find("sim state: object 0 must be "), std::string::npos) << refused;
}

}  // namespace
}  // namespace affmap::server
