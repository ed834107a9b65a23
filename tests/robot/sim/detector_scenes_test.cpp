// The push preset's change detector, on the supervoxels the push preset's
// perception gives, against the simulator's push truth on generated tuning
// scenes (never the evaluation families): for every movable object, a push
// on its largest supervoxel and on its side facing the robot, as the
// explorer would act there (the supervoxel's centroid and normal). This is
// what bounds a push run's labels away from the kitchen: flat things slid
// within their plane (books, trays, plates) change at their edges only.

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/explore/effect_detectors.h"
#include "engine/explore/perception_pipeline.h"
#include "robot/sim/scene_generator.h"
#include "sim_fixtures.h"

namespace affmap::robot::sim {
namespace {

namespace explore = engine::explore;

/// Tuning scenes 1..N: 3 in the suite (20 s); AFFMAP_DETECTOR_SCENES=10 for
/// the README's figure (a minute).
std::uint64_t scene_count() {
  const char* n = std::getenv("AFFMAP_DETECTOR_SCENES");
  return n && std::atoi(n) > 0 ? static_cast<std::uint64_t>(std::atoi(n)) : 3;
}

nlohmann::json push_preset() {
  std::ifstream in(std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments/push.json");
  return nlohmann::json::parse(in);
}

/// The simulator's push truth of a segment as a run records it: most of its points afford push.
bool truth_of(const SimRobot& robot, const core::Cloud& cloud, const core::Segment& segment) {
  core::Cloud points;
  for (const auto i : segment.point_indices) points.points.push_back(cloud.points[i]);
  points.width = static_cast<std::uint32_t>(points.points.size());
  points.height = 1;
  const std::vector<std::uint8_t> truth = robot.ground_truth("push", points);
  std::size_t yes = 0;
  for (const auto t : truth) yes += t;
  return 2 * yes > truth.size();
}

struct Tally {
  int agree = 0, total = 0, positives = 0, undecided = 0;
};

TEST(DetectorOnTuningScenes, PushPresetLabelsAgreeWithTheTruth) {
  const nlohmann::json preset = push_preset();
  const explore::PerceptionOptions perception = explore::perception_from_json(preset["perception"]);
  const explore::DetectorOptions detectors = explore::detectors_from_json(preset["detectors"]);
  const explore::SceneDescriber describe = explore::make_describer(perception);
  std::map<std::string, Tally> by_kind;
  Tally all;
  const std::uint64_t scenes = scene_count();
  for (std::uint64_t seed = 1; seed <= scenes; ++seed) {
    const GeneratedScene generated = generate_scene("tuning", seed);
    std::map<std::string, std::string> kinds;
    for (const GeneratedObject& o : generated.objects) kinds[o.name] = o.kind;
    SimOptions options;
    options.seed = seed;
    SimRobot robot(generated.scene, options);
    explore::ChangeEffectDetector detector(detectors.change, perception.workspace);
    std::vector<GeneratedObject> targets = generated.objects;
    for (int k = 0; k < 8; ++k) targets.push_back({"table", "table", false});
    int table_push = 0;
    for (const GeneratedObject& object : targets) {
      const bool table = object.name == "table";
      for (int face = 0; face < (table ? 1 : 2); ++face) {
        explore::Scene before = describe(robot.observe());
        const std::vector<int> labels = robot.object_labels(before.observation.cloud);
        const int index = robot.scene().find(object.name);
        // face 0: the object's largest supervoxel; 1: the one facing the robot most.
        const core::Segment* target = nullptr;
        float best = -1e9f;
        std::vector<const core::Segment*> of_table;
        for (const core::Segment& s : before.segmentation.segments) {
          if (s.point_indices.size() < 20 || testing::majority(labels, s) != index) continue;
          of_table.push_back(&s);
          const float score = face == 0 ? static_cast<float>(s.point_indices.size()) : -s.normal.z();
          if (score > best) best = score, target = &s;
        }
        // The table: eight of its supervoxels spread over it.
        if (table && !of_table.empty()) target = of_table[(of_table.size() * table_push++) / 8];
        if (!target) continue;
        const bool truth = truth_of(robot, before.observation.cloud, *target);
        core::Action action;
        action.primitive = core::Primitive::push;
        action.target = target->centroid;
        action.normal = target->normal;
        const core::Outcome outcome = robot.execute(action);
        if (outcome.status != core::OutcomeStatus::executed) continue;
        const std::string effect = to_string(core::Primitive::push, robot.last_effect());
        core::Observation after = robot.observe();
        after.cloud.labels.clear();
        before.observation.cloud.labels.clear();
        const explore::Detection d = detector.detect({before, *target, action, outcome, after});
        Tally& k = by_kind[object.kind];
        if (d.kind != explore::Detection::Kind::labelled) {
          ++k.undecided, ++all.undecided;
          continue;
        }
        const bool detected = d.label == core::Label::effect;
        for (Tally* t : {&k, &all}) {
          ++t->total;
          t->agree += detected == truth;
          t->positives += truth;
        }
        if (detected != truth) {
          const engine::perception::ChangeDetector raw(detectors.change);
          const core::Cloud cropped = raw.crop_after(after.cloud, before.observation.cloud, perception.workspace);
          const auto r = raw.detect_on_surface(before.observation.cloud, cropped, before.segmentation, target->id);
          std::printf("%s %s (%s) face %d: detected %d, truth %d; gone %zu covered %zu evidence %zu of %zu, fraction %.2f, shift %.1f, "
                      "surface %d (%zu neighbours); %s\n",
                      generated.name.c_str(), object.name.c_str(), object.kind.c_str(), face, detected, truth,
                      r.gone_points, r.covered_points, r.evidence(), r.valid_points, r.fraction, r.colour_shift, r.surface_neighbour,
                      raw.same_surface(before.observation.cloud, before.segmentation, target->id).size(), effect.c_str());
        }
      }
    }
  }
  for (const auto& [kind, t] : by_kind) {
    std::printf("%-14s %2d / %2d agree, %2d afford push, %d undecided\n", kind.c_str(), t.agree, t.total, t.positives,
                t.undecided);
  }
  std::printf("push preset's change detector vs truth on tuning 1-%d: %d / %d agree (%.1f %%)\n", static_cast<int>(scenes), all.agree, all.total,
              100.0 * all.agree / std::max(1, all.total));
  EXPECT_GE(all.total, 30);
  EXPECT_GE(all.positives, 10);
  EXPECT_GE(all.agree, 0.85 * all.total);
}

}  // namespace
}  // namespace affmap::robot::sim
