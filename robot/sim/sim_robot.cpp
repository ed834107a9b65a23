#include "robot/sim/sim_robot.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>
#include <utility>

#include "engine/core/error.h"
#include "robot/sim/scene_json.h"

namespace affmap::robot::sim {
namespace {

constexpr float kTruthTolerance = 0.015f;  // metres from the nearest surface

}  // namespace

SimRobot::SimRobot(Scene scene, const SimOptions& options)
    : scene_(std::move(scene)),
      options_(options),
      kinect_((options.validate(), options.kinect)),
      world_(scene_, options.physics),
      physics_(options.physics),
      truth_(options.physics, options.truth_budget),
      rng_(internal::mix64(options.seed ^ 0x5eed5eed5eedULL)) {
  world_.write_poses(scene_);  // as it settled
}

core::Observation SimRobot::observe() {
  Frame frame = kinect_.render(scene_, time_, options_.seed, frame_++);
  core::Observation observation;
  observation.cloud = std::move(frame.cloud);
  observation.rgb = std::move(frame.image);
  observation.gripper_opening = last_opening_;
  observation.stamp = time_;
  time_ += options_.frame_period;
  if (reset_pending_) {
    // The robot has seen what its action did; now the experimenter puts
    // back what fell or strayed, before the next interaction.
    const Scene before = scene_;
    const World world_before = world_;
    try {
      last_effect_.reset = physics_.reset(world_, scene_, rng_, put_back_);
    } catch (const PhysicsDiverged& e) {
      // Settling what was put back diverged: leave the scene as the robot
      // left it; the next reset puts that object back too.
      world_ = world_before;
      scene_ = before;
      last_effect_.reset.clear();
      if (e.object() >= 0) put_back_.push_back(static_cast<std::size_t>(e.object()));
      reset_pending_ = false;
      return observation;
    }
    put_back_.clear();
    reset_pending_ = false;
    if (!last_effect_.reset.empty()) {
      truth_.forget(before, scene_);
      ++world_version_;
    }
  }
  return observation;
}

core::Outcome SimRobot::execute(const core::Action& action) {
  if (!action.target.allFinite() || !action.normal.allFinite()) {
    throw Error("sim: the action's target and normal must be finite");
  }
  const Eigen::Vector3f target = world_from_camera() * action.target;
  const Eigen::Vector3f normal = world_from_camera().linear() * action.normal;
  const Scene before = scene_;
  const World world_before = world_;
  // A paced simulator shows the motion as it happens: the scene a frame
  // period of simulated time apart, recorded as the physics steps (reading
  // it only), played back while execute() takes the motion's time.
  std::vector<std::pair<double, Scene>> recorded;
  if (options_.pacing > 0.0) {
    const double start = world_.time();
    const int every = std::max(1, static_cast<int>(std::lround(options_.frame_period / options_.physics.timestep)));
    world_.observe_steps(
        [&recorded, &before, start](const World& w) {
          Scene s = before;
          w.write_poses(s);
          recorded.emplace_back(w.time() - start, std::move(s));
        },
        every);
  }
  struct Unobserved {
    World& world;
    ~Unobserved() { world.observe_steps({}, 0); }
  } unobserved{world_};
  try {
    last_effect_ = physics_.apply(world_, scene_, action.primitive, target, normal, action.arm, time_, rng_);
  } catch (const PhysicsDiverged& e) {
    // A contact MuJoCo could not resolve: the action failed, as a robot's
    // can, and the scene is as it was before it (nothing to learn from).
    world_ = world_before;
    scene_ = before;
    last_effect_ = Effect{};
    last_effect_.outcome.status = core::OutcomeStatus::failed;
    last_effect_.outcome.reason = std::string(e.what()) + "; the scene is put back as it was before the action";
    // The experimenter puts that object back in its place, as one that fell.
    if (e.object() >= 0) put_back_.push_back(static_cast<std::size_t>(e.object()));
  }
  truth_.forget(before, scene_);
  last_opening_ = last_effect_.outcome.gripper_opening.value_or(0.0);
  reset_pending_ = true;
  ++world_version_;
  const double started = time_;
  time_ += last_effect_.outcome.duration;
  if (options_.pacing > 0.0) play(std::move(recorded), last_effect_.outcome.duration, scene_, started);
  return last_effect_.outcome;
}

void SimRobot::show(Scene scene, double time) {
  {
    const std::lock_guard<std::mutex> lock(shown_mutex_);
    shown_.scene = std::move(scene);
    shown_.time = time;
    ++shown_.sequence;
  }
  shown_changed_.notify_all();
}

void SimRobot::play(std::vector<std::pair<double, Scene>> recorded, double seconds, const Scene& last,
                    double start_time) {
  using Clock = std::chrono::steady_clock;
  const auto begin = Clock::now();
  const auto at = [&](double simulated) {
    return begin + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.pacing * simulated));
  };
  // The physics steps the motion and what settles after it; the primitive's
  // duration also counts the arm's way there and back: the stepped motion
  // is fitted into it when it is longer.
  const double stepped = recorded.empty() ? 0.0 : recorded.back().first;
  const double scale = stepped > seconds && stepped > 0.0 ? seconds / stepped : 1.0;
  for (auto& [t, scene] : recorded) {
    std::this_thread::sleep_until(at(t * scale));
    show(std::move(scene), start_time + t * scale);
  }
  show(last, start_time + seconds);
  std::this_thread::sleep_until(at(seconds));
}

std::optional<Robot::View> SimRobot::next_view(std::uint64_t after, double timeout_seconds) {
  if (!streams_views()) return std::nullopt;
  Shown shown;
  {
    std::unique_lock<std::mutex> lock(shown_mutex_);
    const auto timeout = std::chrono::duration<double>(std::isfinite(timeout_seconds) ? std::max(0.0, timeout_seconds) : 0.0);
    if (!shown_changed_.wait_for(lock, timeout, [&] { return shown_.sequence > after; })) return std::nullopt;
    shown = shown_;
  }
  // The views' noise is their own (a seed of their own, numbered by view):
  // observe()'s frames are the same whether views are taken or not.
  constexpr std::uint64_t kViewNoise = 0x76696577ULL;  // "view"
  Frame frame = kinect_.render(shown.scene, shown.time, options_.seed ^ kViewNoise, shown.sequence);
  View view;
  view.sequence = shown.sequence;
  view.observation.cloud = std::move(frame.cloud);
  view.observation.cloud.labels.clear();
  view.observation.stamp = shown.time;
  return view;
}

std::uint64_t SimRobot::shown_sequence() const {
  const std::lock_guard<std::mutex> lock(shown_mutex_);
  return shown_.sequence;
}

bool SimRobot::wait(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) {
    throw Error("sim: a wait must be a finite, non-negative number of seconds, got " + std::to_string(seconds));
  }
  const double from = time_;
  time_ += seconds;
  if (options_.pacing > 0.0) {
    show(scene_, from);
    std::this_thread::sleep_for(std::chrono::duration<double>(options_.pacing * seconds));
    show(scene_, time_);
  }
  return true;
}

namespace {

bool same_point(const core::Point& a, const core::Point& b) {
  return std::memcmp(&a, &b, sizeof(core::Point)) == 0;
}

}  // namespace

const std::vector<SurfacePoint>& SimRobot::nearest_parts(const core::Cloud& cloud) const {
  NearestMemo& memo = nearest_memo_;
  const std::size_t n = cloud.size();
  if (n > 0 && memo.data == cloud.points.data() && memo.size == n && memo.world_version == world_version_ &&
      same_point(memo.first, cloud.points.front()) && same_point(memo.middle, cloud.points[n / 2]) &&
      same_point(memo.last, cloud.points.back())) {
    return memo.parts;
  }
  memo.data = nullptr;  // valid again once filled
  memo.parts = parts_of(cloud);
  if (n > 0) {
    memo.data = cloud.points.data();
    memo.size = n;
    memo.world_version = world_version_;
    memo.first = cloud.points.front();
    memo.middle = cloud.points[n / 2];
    memo.last = cloud.points.back();
  }
  return memo.parts;
}

std::vector<SurfacePoint> SimRobot::parts_of(const core::Cloud& cloud) const {
  // Per part: the inverse of its world pose and its box grown by the
  // tolerance. A point outside that box is farther than the tolerance from
  // the part, so the part cannot be the nearest one within it.
  struct PartFrame {
    int object;
    std::size_t part;
    Eigen::Isometry3f world_to_part;
    Eigen::AlignedBox3f box;
  };
  std::vector<Eigen::AlignedBox3f> object_boxes;
  std::vector<PartFrame> frames;
  for (std::size_t j = 0; j < scene_.objects.size(); ++j) {
    const SceneObject& object = scene_.objects[j];
    Eigen::AlignedBox3f whole;
    for (std::size_t p = 0; p < object.parts.size(); ++p) {
      Eigen::AlignedBox3f box = object.part_world_box(p);
      whole.extend(box);
      box.min().array() -= kTruthTolerance;
      box.max().array() += kTruthTolerance;
      frames.push_back({static_cast<int>(j), p, object.part_pose(p).inverse(Eigen::Isometry), box});
    }
    whole.min().array() -= kTruthTolerance;
    whole.max().array() += kTruthTolerance;
    object_boxes.push_back(whole);
  }
  std::vector<SurfacePoint> nearest(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const core::Point& p = cloud.points[i];
    if (!p.valid()) continue;
    const Eigen::Vector3f world = world_from_camera() * Eigen::Vector3f(p.x, p.y, p.z);
    float best = kTruthTolerance;
    std::size_t f = 0;
    while (f < frames.size()) {
      // One object at a time: its distance is the smallest over its parts.
      const int j = frames[f].object;
      std::size_t end = f;
      while (end < frames.size() && frames[end].object == j) ++end;
      if (!object_boxes[static_cast<std::size_t>(j)].contains(world)) {
        f = end;
        continue;
      }
      float d = Shape::kMiss;
      std::size_t part = 0;
      for (; f < end; ++f) {
        if (!frames[f].box.contains(world)) continue;
        const float dp = scene_.objects[static_cast<std::size_t>(j)].parts[frames[f].part].shape.signed_distance(
            frames[f].world_to_part * world);
        if (dp < d) d = dp, part = frames[f].part;
      }
      d = std::abs(d);
      if (d < best) {
        best = d;
        nearest[i] = {j, part, world};
      }
    }
  }
  return nearest;
}

std::vector<std::uint8_t> SimRobot::ground_truth(std::string_view affordance,
                                                 const core::Cloud& cloud) const {
  if (affordance != "push" && affordance != "press" && affordance != "lift") {
    throw Error("ground truth: affordance must be \"push\", \"press\" or \"lift\", got \"" +
                std::string(affordance) + "\"");
  }
  const std::vector<SurfacePoint>& nearest = nearest_parts(cloud);
  if (affordance == "push") return truth_.push(world_, scene_, nearest);
  if (affordance == "lift") return truth_.lift(world_, scene_, nearest);
  return truth_.press(world_, scene_, nearest);
}

std::vector<std::uint8_t> SimRobot::target_truth(std::string_view affordance,
                                                 const std::vector<Eigen::Vector3f>& targets,
                                                 const std::vector<Eigen::Vector3f>& normals) const {
  if (affordance != "push" && affordance != "press" && affordance != "lift") {
    throw Error("ground truth: affordance must be \"push\", \"press\" or \"lift\", got \"" +
                std::string(affordance) + "\"");
  }
  if (normals.size() != targets.size()) {
    throw Error("target truth: " + std::to_string(targets.size()) + " targets but " +
                std::to_string(normals.size()) + " normals");
  }
  core::Cloud cloud;
  cloud.points.reserve(targets.size());
  for (const Eigen::Vector3f& t : targets) {
    core::Point p;
    p.x = t.x(), p.y = t.y(), p.z = t.z();
    cloud.points.push_back(p);
  }
  cloud.width = static_cast<std::uint32_t>(cloud.points.size());
  const std::vector<SurfacePoint> parts = parts_of(cloud);
  if (affordance == "press") return truth_.press(world_, scene_, parts);
  if (affordance == "lift") return truth_.lift_at(world_, scene_, parts);
  std::vector<Eigen::Vector3f> world_normals;
  world_normals.reserve(normals.size());
  for (const Eigen::Vector3f& n : normals) world_normals.push_back(world_from_camera().linear() * n);
  return truth_.push_at(world_, scene_, parts, world_normals);
}

std::optional<bool> SimRobot::truth_at(core::Primitive primitive, const Eigen::Vector3f& target,
                                       const Eigen::Vector3f& normal) const {
  const Eigen::Vector3f at = world_from_camera() * target;
  Eigen::Vector3f n = world_from_camera().linear() * normal;
  n = n.norm() > 1e-6f ? Eigen::Vector3f(n.normalized()) : Eigen::Vector3f::UnitZ();
  World copy = world_;
  if (primitive == core::Primitive::press) return physics_.press_activates(copy, scene_, at, n);
  // The object the target lies on, as the truth's points do (within its tolerance).
  int object = -1;
  float best = kTruthTolerance;
  for (std::size_t j = 0; j < scene_.objects.size(); ++j) {
    const float d = std::abs(scene_.objects[j].signed_distance(at));
    if (d < best) best = d, object = static_cast<int>(j);
  }
  if (object < 0 || scene_.objects[static_cast<std::size_t>(object)].fixed) return std::nullopt;
  if (primitive == core::Primitive::lift) return physics_.lift_holds(copy, scene_, at);
  const double enough = RolloutTruth::kVisibleMove;
  return physics_.push_displacement(copy, scene_, at, n, static_cast<std::size_t>(object), enough) >= enough;
}

std::vector<int> SimRobot::object_labels(const core::Cloud& cloud) const {
  const std::vector<SurfacePoint>& nearest = nearest_parts(cloud);
  std::vector<int> labels(cloud.size(), -1);
  for (std::size_t i = 0; i < cloud.size(); ++i) labels[i] = nearest[i].object;
  return labels;
}

std::unique_ptr<SimRobot> make_sim_robot(const std::string& scene, const SimOptions& options) {
  return std::make_unique<SimRobot>(load_scene(scene_file(scene)), options);
}

}  // namespace affmap::robot::sim
