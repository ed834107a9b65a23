#include "server/run/run.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <utility>

#include "engine/core/error.h"

namespace affmap::server {
namespace {

using Clock = std::chrono::steady_clock;
using engine::explore::Phase;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

Run::Run(std::unique_ptr<robot::Robot> robot, std::unique_ptr<engine::explore::Explorer> explorer,
         TruthFunction truth, RunLimits limits)
    : robot_(std::move(robot)), explorer_(std::move(explorer)), truth_(std::move(truth)), limits_(limits) {
  AFFMAP_CHECK(robot_ && explorer_);
  if (limits_.max_empty_scenes < 1 || limits_.max_empty_scenes > 1000) {
    throw Error("run limit max_empty_scenes must be in [1, 1000], got " +
                std::to_string(limits_.max_empty_scenes));
  }
  if (limits_.metrics_every < 1 || limits_.metrics_every > 100000) {
    throw Error("run limit metrics_every must be in [1, 100000], got " + std::to_string(limits_.metrics_every));
  }
}

bool Run::measures(std::int64_t iteration) const {
  return iteration % limits_.metrics_every == 0 || iteration == limits_.last_iteration;
}

std::string PointObjects::majority(const std::vector<std::uint32_t>& points) const {
  std::map<int, std::size_t> votes;
  for (const std::uint32_t i : points) {
    if (i < per_point.size()) ++votes[per_point[i]];
  }
  const auto most = std::max_element(votes.begin(), votes.end(),
                                     [](const auto& a, const auto& b) { return a.second < b.second; });
  if (most == votes.end() || most->first < 0 || static_cast<std::size_t>(most->first) >= names.size()) return "";
  return names[static_cast<std::size_t>(most->first)];
}

double Run::truth_fraction(const std::vector<std::uint32_t>& points) const {
  std::size_t yes = 0;
  for (const std::uint32_t i : points) yes += i < scene_truth_.size() && scene_truth_[i] ? 1 : 0;
  return points.empty() ? 0.0 : static_cast<double>(yes) / static_cast<double>(points.size());
}

std::optional<IterationReport> Run::step() {
  if (awaiting_label()) throw Error("the run awaits an operator's label");
  // When the step fails, a truth still running (it reads the world) is
  // waited for before the error leaves, and not used.
  struct Join {
    std::future<double>& pending;
    ~Join() {
      if (pending.valid()) pending.wait();
    }
  } join{pending_truth_};
  unreachable_ = 0;
  observe_ms_ = execute_ms_ = truth_ms_ = 0;
  waited_seconds_ = 0;
  int empty_scenes = 0;
  for (;;) {
    if (explorer_->phase() == Phase::needs_observation) {
      const auto start = Clock::now();
      core::Observation observation = awaited(robot_->observe());
      observe_ms_ += ms_since(start);
      // Truth is taken from the world as observed, beside the description
      // (the metrics' cost off the iteration's path); the labels leave the
      // observation before the explorer sees it.
      start_truth(observation.cloud);
      observation.cloud.labels.clear();
      explorer_->observe(std::move(observation));
      if (measured_ && target_truth_) take_target_truth();
    }
    const std::optional<core::Action> action = explorer_->next_action();
    finish_truth();  // before the robot is called again, and before any listener
    if (!action) {
      if (++empty_scenes >= limits_.max_empty_scenes) {
        throw Error("no reachable target in " + std::to_string(empty_scenes) +
                    " consecutive scenes (" + std::to_string(unreachable_) +
                    " unreachable targets): check the workspace and the robot's reach");
      }
      continue;  // the explorer now needs a new observation
    }
    for (RunListener* listener : listeners_) listener->on_action(*action, *explorer_);
    auto start = Clock::now();
    const core::Outcome outcome = execute(*action);
    execute_ms_ += ms_since(start);
    if (outcome.status == core::OutcomeStatus::unreachable) {
      ++unreachable_;
      explorer_->unreachable(outcome);
      continue;
    }
    start = Clock::now();
    core::Observation after = robot_->observe();
    observe_ms_ += ms_since(start);
    after.cloud.labels.clear();  // ground truth stays out of detection
    const auto interaction = explorer_->outcome(outcome, std::move(after));
    if (!interaction) return std::nullopt;  // awaiting an operator's label
    return complete(*interaction);
  }
}

namespace {

/// Tells the listeners that the thread waits for the robot, and that it is
/// back (on_robot does not throw: it is called from a destructor too).
struct RobotTime {
  const std::vector<RunListener*>& listeners;
  explicit RobotTime(const std::vector<RunListener*>& l) : listeners(l) {
    for (RunListener* listener : listeners) listener->on_robot(true);
  }
  ~RobotTime() {
    for (RunListener* listener : listeners) listener->on_robot(false);
  }
};

}  // namespace

core::Outcome Run::execute(const core::Action& action) {
  const RobotTime robot_time(listeners_);
  return robot_->execute(action);
}

bool Run::wait(double seconds) {
  const RobotTime robot_time(listeners_);
  return robot_->wait(seconds);
}

void Run::start_truth(const core::Cloud& cloud) {
  scene_truth_.clear();
  measured_ = (truth_ || target_truth_) && measures(explorer_->iteration() + 1);
  const bool per_point = measured_ && !target_truth_;
  if (!per_point && !objects_) return;
  // The truth's own copy: the explorer keeps the observation (without labels).
  auto observed = std::make_shared<const core::Cloud>(cloud);
  pending_truth_ = std::async(std::launch::async, [this, observed, per_point] {
    const auto start = Clock::now();
    if (per_point) scene_truth_ = truth_(*observed, observed->labels);
    if (objects_) scene_objects_ = objects_(*observed);
    return ms_since(start);
  });
}

void Run::finish_truth() {
  if (pending_truth_.valid()) truth_ms_ += pending_truth_.get();
}

void Run::take_target_truth() {
  finish_truth();  // the object source reads the world too
  const auto start = Clock::now();
  const auto& segments = explorer_->scene().segmentation.segments;
  std::vector<Eigen::Vector3f> targets, normals;
  targets.reserve(segments.size());
  normals.reserve(segments.size());
  for (const core::Segment& s : segments) {
    targets.push_back(s.centroid);
    normals.push_back(s.normal);
  }
  std::vector<std::uint8_t> truth = target_truth_(targets, normals);
  if (truth.size() != segments.size()) {
    throw Error("the target truth gave " + std::to_string(truth.size()) + " values for " +
                std::to_string(segments.size()) + " supervoxels");
  }
  scene_truth_ = std::move(truth);
  truth_ms_ += ms_since(start);
}

double Run::segment_truth(const core::Segment& segment) const {
  if (!target_truth_) return truth_fraction(segment.point_indices);
  return segment.id < scene_truth_.size() && scene_truth_[segment.id] ? 1.0 : 0.0;
}

core::Observation Run::awaited(core::Observation observation) {
  double waited = 0.0;
  while (const std::optional<engine::explore::Wait> wait = explorer_->wait_before(observation)) {
    if (waited + wait->step_seconds > wait->max_seconds + 1e-9 || !this->wait(wait->step_seconds)) break;
    waited += wait->step_seconds;
    observation = robot_->observe();
  }
  waited_seconds_ += waited;
  return observation;
}

IterationReport Run::label(core::Label answer) {
  if (!awaiting_label()) throw Error("the run is not awaiting a label");
  return complete(explorer_->label(answer));
}

IterationReport Run::complete(const engine::explore::Interaction& interaction) {
  IterationReport report;
  report.interaction = interaction;
  const auto& model = explorer_->model();
  report.samples_effect = model.sample_count(core::Label::effect);
  report.samples_no_effect = model.sample_count(core::Label::no_effect);
  report.components_effect = model.component_count(core::Label::effect);
  report.components_no_effect = model.component_count(core::Label::no_effect);
  report.unreachable_before = unreachable_;
  report.times = explorer_->stage_times();
  report.observe_ms = observe_ms_;
  report.execute_ms = execute_ms_;
  report.truth_ms = truth_ms_;
  report.waited_seconds = waited_seconds_;
  if (measured_ && target_truth_) {
    report.quality = engine::explore::soft_quality(explorer_->relevance(),
                                                   std::vector<bool>(scene_truth_.begin(), scene_truth_.end()));
  } else if (measured_) {
    report.quality = explorer_->quality(scene_truth_);
  }
  const auto& segments = explorer_->scene().segmentation.segments;
  if (interaction.action.segment_id < segments.size()) {
    const core::Segment& target = segments[interaction.action.segment_id];
    if (measured_) report.target_truth = segment_truth(target) > 0.5;
    if (objects_) report.target_object = scene_objects_.majority(target.point_indices);
  }
  for (RunListener* listener : listeners_) listener->on_iteration(report, *explorer_);
  return report;
}

}  // namespace affmap::server
