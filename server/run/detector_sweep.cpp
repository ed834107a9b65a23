#include "server/run/detector_sweep.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>

#include "engine/core/error.h"
#include "engine/core/options_json.h"
#include "engine/explore/effect_detectors.h"
#include "engine/explore/metrics.h"
#include "engine/explore/perception_pipeline.h"
#include "robot/sim/sim_robot.h"
#include "server/run/robot_factory.h"
#include "server/run/sample_rows.h"

namespace affmap::server {
namespace {

/// Which supervoxels to act at: those on the objects asked for, at most
/// `per_object` of each, spread evenly over its supervoxels in id order.
std::vector<std::size_t> planned(const std::vector<std::string>& object_of, const SweepOptions& options) {
  std::map<std::string, std::vector<std::size_t>> by_object;
  for (std::size_t s = 0; s < object_of.size(); ++s) by_object[object_of[s]].push_back(s);
  for (const std::string& name : options.objects) {
    if (by_object.count(name) == 0) {
      std::string seen;
      for (const auto& [object, segments] : by_object) {
        if (!object.empty()) seen += (seen.empty() ? "" : ", ") + object;
      }
      throw Error("--objects: no supervoxel of the first frame lies on \"" + name + "\" (seen: " + seen + ")");
    }
  }
  std::vector<std::size_t> out;
  for (const auto& [object, segments] : by_object) {
    if (!options.objects.empty() &&
        std::find(options.objects.begin(), options.objects.end(), object) == options.objects.end()) {
      continue;
    }
    const std::size_t n = segments.size();
    const std::size_t take = options.per_object > 0 ? std::min<std::size_t>(n, options.per_object) : n;
    for (std::size_t k = 0; k < take; ++k) out.push_back(segments[k * n / take]);
  }
  std::sort(out.begin(), out.end());
  return out;
}

struct Tally {
  int tried = 0, executed = 0, decided = 0, truth = 0, detected = 0, agree = 0;
  int missed = 0;      // truth 1, detected 0
  int false_hit = 0;   // truth 0, detected 1
  int rollouts = 0, rollout_agree = 0;  // the truth's rollout at the target, where there is one

  void add(const SweepRow& row) {
    ++tried;
    if (row.outcome.status != core::OutcomeStatus::executed) return;
    ++executed;
    if (!row.detected) return;
    ++decided;
    truth += row.truth;
    detected += *row.detected;
    agree += *row.detected == row.truth;
    missed += row.truth && !*row.detected;
    false_hit += !row.truth && *row.detected;
    if (row.truth_at_target) {
      ++rollouts;
      rollout_agree += *row.truth_at_target == *row.detected;
    }
  }
};

std::string percent(int part, int whole) {
  return whole > 0 ? std::to_string(static_cast<int>(100.0 * part / whole + 0.5)) + " %" : "-";
}

std::string line(const std::string& name, const Tally& t) {
  char text[256];
  std::snprintf(text, sizeof text, "%-22s %5d %8d %7d %6d %8d %6d %9s %7d %9d %10s\n", name.c_str(), t.tried,
                t.executed, t.decided, t.truth, t.detected, t.agree, percent(t.agree, t.decided).c_str(), t.missed,
                t.false_hit, percent(t.rollout_agree, t.rollouts).c_str());
  return text;
}

std::string xyz(const Eigen::Vector3f& v) {
  return core::exact_text(v.x()) + "," + core::exact_text(v.y()) + "," + core::exact_text(v.z());
}

}  // namespace

SweepResult sweep_detector(const engine::explore::ExperimentConfig& config, std::uint64_t seed,
                           const SweepOptions& options, const SweepProgress& progress) {
  using namespace engine::explore;
  ExperimentConfig c = config;
  c.seed = seed;
  nlohmann::json settings = c.robot;
  if (!settings.is_object()) settings = nlohmann::json::object();
  if (!options.scene.empty()) settings["sim"]["scene"] = options.scene;
  BuiltRobot built = build_robot(RobotChoice{}, settings, c.affordance.name, c.seed_for("robot"));
  auto* sim = dynamic_cast<robot::sim::SimRobot*>(built.robot.get());
  AFFMAP_CHECK(sim != nullptr);
  const SceneDescriber describe = make_describer(c.perception);
  const std::unique_ptr<EffectDetector> detector =
      make_detector(c.affordance.detector, c.detectors, c.perception.workspace);

  SweepResult result;
  result.affordance = c.affordance.name;
  result.scene = built.description.value("scene", "");
  if (!options.start_state.is_null()) {
    sim->restore_state(options.start_state);
    result.from_state = true;
  }
  core::Observation first = sim->observe();
  const PointObjects objects = built.objects(first.cloud);
  core::Cloud labelled = first.cloud;
  first.cloud.labels.clear();
  const Scene before = describe(first);
  result.supervoxels = before.size();
  std::vector<std::string> object_of(before.size());
  for (std::size_t s = 0; s < before.size(); ++s) {
    object_of[s] = objects.majority(before.segmentation.segments[s].point_indices);
  }
  const std::vector<std::size_t> plan = planned(object_of, options);
  // The truth as a run takes it, before it acts; the state after it, with
  // its answers remembered, is where every action starts.
  const std::vector<bool> truth =
      segment_truth(before.segmentation, built.truth(labelled, labelled.labels));
  const nlohmann::json start = sim->state();
  for (const std::size_t s : plan) {
    const core::Segment& segment = before.segmentation.segments[s];
    sim->restore_state(start);
    const core::Action action{c.affordance.primitive, segment.centroid, segment.normal, core::Arm::automatic,
                              segment.id};
    SweepRow row;
    row.segment = segment.id;
    row.object = object_of[s];
    row.truth = truth[s];
    row.target = segment.centroid;
    row.normal = segment.normal;
    row.truth_at_target = sim->truth_at(action.primitive, segment.centroid, segment.normal);
    row.outcome = sim->execute(action);
    const robot::sim::Effect& effect = sim->last_effect();
    for (std::size_t k = 0; k < effect.moved.size(); ++k) {
      row.moved.emplace_back(effect.moved[k], k < effect.moved_by.size() ? effect.moved_by[k].norm() : 0.0f);
    }
    if (row.outcome.status == core::OutcomeStatus::executed) {
      core::Observation after = sim->observe();
      after.cloud.labels.clear();
      const Detection d = detector->detect({before, segment, action, row.outcome, after});
      if (d.kind == Detection::Kind::labelled) {
        row.detected = d.label == core::Label::effect;
      } else {
        row.undecided = d.kind == Detection::Kind::ask_operator ? "the detector asks an operator" : d.reason;
      }
    }
    result.rows.push_back(std::move(row));
    if (progress) progress(result, plan.size());
  }
  sim->restore_state(start);
  return result;
}

std::string sweep_table(const SweepResult& result) {
  std::map<std::string, Tally> by_object;
  Tally all;
  for (const SweepRow& row : result.rows) {
    by_object[row.object.empty() ? "(nothing)" : row.object].add(row);
    all.add(row);
  }
  std::string out = result.affordance + " on " + result.scene + ": " + std::to_string(result.rows.size()) +
                    (result.from_state ? " of the stored state's first frame's " : " of the first frame's ") +
                    std::to_string(result.supervoxels) + " supervoxels, each from the same state\n";
  char header[256];
  std::snprintf(header, sizeof header, "%-22s %5s %8s %7s %6s %8s %6s %9s %7s %9s %10s\n", "object", "tried",
                "executed", "decided", "truth", "detected", "agree", "agreement", "missed", "false_hit",
                "at_target");
  out += header;
  for (const auto& [name, t] : by_object) out += line(name, t);
  out += line("all", all);
  if (all.rollouts > 0) {
    out += "at_target: the detector against the truth's own rollout aimed at exactly the target (the truth "
           "decides groups of points by one rollout each; where this agrees and `agreement` does not, the "
           "groups are the cause)\n";
  }
  return out;
}

void write_sweep_csv(const std::string& path, const SweepResult& result) {
  std::ofstream out(path, std::ios::binary);
  out << "segment,object,truth,truth_at_target,detected,undecided,outcome,reason,outcome_arm,gripper_opening,shortfall,"
         "target_x,target_y,target_z,normal_x,normal_y,normal_z,moved\n";
  for (const SweepRow& row : result.rows) {
    std::string moved;
    for (const auto& [name, by] : row.moved) {
      char cm[32];
      std::snprintf(cm, sizeof cm, ":%.1f", 100.0 * by);
      moved += (moved.empty() ? "" : " ") + name + cm;
    }
    out << row.segment << ',' << csv_field(row.object) << ',' << (row.truth ? 1 : 0) << ','
        << (row.truth_at_target ? (*row.truth_at_target ? "1" : "0") : "") << ','
        << (row.detected ? (*row.detected ? "1" : "0") : "") << ',' << csv_field(row.undecided) << ','
        << core::to_string(row.outcome.status) << ',' << csv_field(row.outcome.reason) << ','
        << core::to_string(row.outcome.arm) << ','
        << (row.outcome.gripper_opening ? core::exact_text(*row.outcome.gripper_opening) : std::string()) << ','
        << (row.outcome.shortfall ? core::exact_text(*row.outcome.shortfall) : std::string()) << ','
        << xyz(row.target) << ',' << xyz(row.normal) << ',' << csv_field(moved) << '\n';
  }
  if (!out.flush()) throw Error(path + ": cannot write the sweep's rows");
}

}  // namespace affmap::server
