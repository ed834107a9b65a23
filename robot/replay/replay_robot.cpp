#include "robot/replay/replay_robot.h"

#include <limits>
#include <utility>

#include "engine/core/error.h"
#include "engine/core/options_json.h"

namespace affmap::robot::replay {
namespace {

using core::show;

// Index of the valid point nearest to p, and its squared distance.
std::pair<std::size_t, float> nearest_point(const core::Cloud& cloud, const Eigen::Vector3f& p) {
  std::size_t best = cloud.size();
  float best_d2 = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const core::Point& q = cloud.points[i];
    if (!q.valid()) continue;
    const float dx = q.x - p.x(), dy = q.y - p.y(), dz = q.z - p.z();
    const float d2 = dx * dx + dy * dy + dz * dz;
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  return {best, best_d2};
}

}  // namespace

void ReplayOptions::validate() const {
  if (!(push_distance > 0.0f && push_distance <= 0.5f)) {
    throw Error("replay option push_distance must be in (0, 0.5] m, got " + show(push_distance));
  }
  if (object_label_min < 1) throw Error("replay option object_label_min must be at least 1");
  if (object_label_group < 1) throw Error("replay option object_label_group must be at least 1");
  if (!(target_radius > 0.0f && target_radius <= 0.2f)) {
    throw Error("replay option target_radius must be in (0, 0.2] m, got " + show(target_radius));
  }
  if (!(reach > 0.0f && reach <= 10.0f)) {
    throw Error("replay option reach must be in (0, 10] m, got " + show(reach));
  }
}

ReplayRobot::ReplayRobot(std::vector<core::Cloud> scenes, ReplayOptions options)
    : scenes_(std::move(scenes)), options_(options), rng_(options.seed) {
  options_.validate();
  if (scenes_.empty()) throw Error("the replay robot needs at least one recorded scene");
  for (std::size_t i = 0; i < scenes_.size(); ++i) {
    scenes_[i].validate();
    if (!scenes_[i].has_labels()) {
      throw Error("replay scene " + std::to_string(i) +
                  " has no per-point labels: the replay needs them to answer actions");
    }
  }
}

core::Observation ReplayRobot::observe() {
  if (!after_pending_) {
    if (options_.order == ReplayOptions::Order::random) {
      index_ = rng_.uniform_index(scenes_.size());
    } else if (started_) {
      index_ = (index_ + 1) % scenes_.size();
    }
    started_ = true;
    current_ = scenes_[index_];
  }
  after_pending_ = false;
  core::Observation observation;
  observation.cloud = current_;
  observation.stamp = clock_ += 1.0;
  return observation;
}

core::Outcome ReplayRobot::execute(const core::Action& action) {
  core::Outcome outcome;
  if (!started_) throw Error("the replay robot was asked to act before observing a scene");
  if (action.primitive != core::Primitive::push) {
    outcome.status = core::OutcomeStatus::failed;
    outcome.reason = "the replay robot replays push only";
    after_pending_ = true;
    return outcome;
  }
  if (action.target.norm() > options_.reach) {
    outcome.status = core::OutcomeStatus::unreachable;
    outcome.reason = "target beyond the arm's reach";
    return outcome;
  }
  const auto [index, d2] = nearest_point(current_, action.target);
  if (index == current_.size() || d2 > options_.target_radius * options_.target_radius) {
    outcome.status = core::OutcomeStatus::unreachable;
    outcome.reason = "no recorded surface at the target";
    return outcome;
  }
  const std::uint32_t label = current_.labels[index];
  if (label >= options_.object_label_min) {
    const std::uint32_t object = label / options_.object_label_group;
    const Eigen::Vector3f away = action.target.normalized() * options_.push_distance;
    for (std::size_t i = 0; i < current_.size(); ++i) {
      if (current_.labels[i] >= options_.object_label_min &&
          current_.labels[i] / options_.object_label_group == object) {
        core::Point& p = current_.points[i];
        p.x += away.x();
        p.y += away.y();
        p.z += away.z();
      }
    }
  }
  outcome.arm = action.target.x() < 0.0f ? core::Arm::left : core::Arm::right;
  after_pending_ = true;
  return outcome;
}

nlohmann::json ReplayRobot::state() const {
  return {{"index", index_}, {"started", started_}, {"clock", clock_}, {"rng", rng_.state()}};
}

void ReplayRobot::restore_state(const nlohmann::json& state) {
  if (!state.is_object() || !state.contains("index") || !state["index"].is_number_unsigned() ||
      !state.contains("started") || !state["started"].is_boolean() || !state.contains("clock") ||
      !state["clock"].is_number() || !state.contains("rng") || !state["rng"].is_string()) {
    throw Error("replay robot state must be {\"index\", \"started\", \"clock\", \"rng\"}");
  }
  const auto index = state["index"].get<std::size_t>();
  if (index >= scenes_.size()) {
    throw Error("replay robot state: scene " + std::to_string(index) + " of " +
                std::to_string(scenes_.size()) + " scenes");
  }
  core::Rng rng = rng_;
  rng.set_state(state["rng"].get<std::string>());
  rng_ = rng;
  index_ = index;
  started_ = state["started"].get<bool>();
  clock_ = state["clock"].get<double>();
  after_pending_ = false;
  if (started_) current_ = scenes_[index_];
}

std::vector<std::uint8_t> ReplayRobot::push_truth(const std::vector<std::uint32_t>& labels) const {
  std::vector<std::uint8_t> truth(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) truth[i] = labels[i] >= options_.object_label_min;
  return truth;
}

}  // namespace affmap::robot::replay
