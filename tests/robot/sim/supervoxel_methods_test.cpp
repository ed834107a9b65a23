// The two supervoxel methods on the simulator's frames: a classifier trained
// on the features of PCL's supervoxels (what the presets segment with)
// scores the organised method's supervoxels of the same frame alike. The
// server's live map relies on it (server/live/live_map.h: it describes its
// views with the organised method whatever the run segments with).

#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/cmm/model.h"
#include "engine/explore/experiment_config.h"
#include "engine/explore/perception_pipeline.h"
#include "sim_fixtures.h"

namespace affmap::robot::sim {
namespace {

using engine::explore::PerceptionOptions;
using engine::explore::Scene;

/// Per point of the frame: P(e|x) of its supervoxel, or -1 outside every one.
std::vector<double> per_point(const Scene& scene, const engine::cmm::Model& model) {
  std::vector<double> map(scene.observation.cloud.points.size(), -1.0);
  const Eigen::VectorXd p = model.evaluate(scene.features).probability;
  for (std::size_t s = 0; s < scene.size(); ++s) {
    for (const std::uint32_t i : scene.segmentation.segments[s].point_indices) map[i] = p[static_cast<Eigen::Index>(s)];
  }
  return map;
}

struct Tally {
  std::size_t tp = 0, fn = 0, tn = 0, fp = 0;
  void add(bool truth, bool said) { (truth ? (said ? tp : fn) : (said ? fp : tn)) += 1; }
  double balanced_accuracy() const {
    return 0.5 * (static_cast<double>(tp) / static_cast<double>(tp + fn) +
                  static_cast<double>(tn) / static_cast<double>(tn + fp));
  }
};

TEST(SupervoxelMethodsOnTheSimulator, AClassifierTrainedOnPclsSupervoxelsScoresTheOrganisedOnesAlike) {
  SimOptions options;
  options.seed = 5;
  SimRobot robot(testing::kitchen(), options);
  const core::Observation view = robot.observe();
  ASSERT_GT(view.cloud.width, 1u);  // organised: the method applies
  const std::vector<int> objects = robot.object_labels(view.cloud);
  // What the classifier learns here: "on an object that is not fixed", a
  // label every point has (the test is about the two segmentations, not
  // about learning an affordance).
  const auto movable = [&](std::size_t point) {
    const int o = objects[point];
    return o >= 0 && !robot.scene().objects[static_cast<std::size_t>(o)].fixed;
  };

  const engine::explore::ExperimentConfig preset =
      engine::explore::load_experiment(std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments/push.json");
  ASSERT_EQ(preset.perception.supervoxels.method, engine::perception::SupervoxelMethod::pcl);
  PerceptionOptions organised = preset.perception;
  organised.supervoxels.method = engine::perception::SupervoxelMethod::organised;
  const Scene pcl_scene = engine::explore::make_describer(preset.perception)(view);
  const Scene organised_scene = engine::explore::make_describer(organised)(view);
  ASSERT_GT(pcl_scene.size(), 200u);

  // Trained on PCL's supervoxels, each labelled by the majority of its points.
  engine::cmm::Model model(static_cast<std::size_t>(pcl_scene.features.rows()), preset.classifier);
  std::size_t positives = 0;
  for (std::size_t s = 0; s < pcl_scene.size(); ++s) {
    const auto& points = pcl_scene.segmentation.segments[s].point_indices;
    std::size_t on = 0;
    for (const std::uint32_t i : points) on += movable(i) ? 1 : 0;
    const bool effect = 2 * on > points.size();
    positives += effect ? 1 : 0;
    model.add(pcl_scene.features.col(static_cast<Eigen::Index>(s)),
              effect ? core::Label::effect : core::Label::no_effect);
  }
  ASSERT_GT(positives, 20u);

  const std::vector<double> by_pcl = per_point(pcl_scene, model);
  const std::vector<double> by_organised = per_point(organised_scene, model);
  Tally pcl_tally, organised_tally;
  std::size_t both = 0, agree = 0;
  double difference = 0;
  for (std::size_t i = 0; i < by_pcl.size(); ++i) {
    if (by_pcl[i] < 0 || by_organised[i] < 0) continue;
    both += 1;
    agree += (by_pcl[i] > 0.5) == (by_organised[i] > 0.5) ? 1 : 0;
    difference += std::abs(by_pcl[i] - by_organised[i]);
    pcl_tally.add(movable(i), by_pcl[i] > 0.5);
    organised_tally.add(movable(i), by_organised[i] > 0.5);
  }
  ASSERT_GT(both, view.cloud.points.size() / 10);
  const double agreement = static_cast<double>(agree) / static_cast<double>(both);
  std::printf("[ measured ] %zu PCL supervoxels, %zu organised; on %zu points of both: the maps agree on %.1f %%, "
              "mean |difference| %.3f; balanced accuracy against the label %.3f (PCL's, trained on) and %.3f "
              "(organised)\n",
              pcl_scene.size(), organised_scene.size(), both, 100.0 * agreement, difference / static_cast<double>(both),
              pcl_tally.balanced_accuracy(), organised_tally.balanced_accuracy());
  // A similar count of supervoxels, the same map on nearly every point.
  EXPECT_GT(organised_scene.size(), pcl_scene.size() * 7 / 10);
  EXPECT_LT(organised_scene.size(), pcl_scene.size() * 13 / 10);
  EXPECT_GT(agreement, 0.95);
  EXPECT_GT(organised_tally.balanced_accuracy(), pcl_tally.balanced_accuracy() - 0.05);
}

}  // namespace
}  // namespace affmap::robot::sim
