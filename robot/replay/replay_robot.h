#pragma once
/// @file
/// A robot that serves recorded real clouds (e.g. the mOSD table scenes) and
/// answers a push with the effect the scene's per-point object labels imply:
/// the object under the target moves, the table does not. The effect reaches
/// the engine only as a changed cloud — its change detector must see it — so
/// the whole loop, perception included, runs on real Kinect data.

#include <cstdint>
#include <vector>

#include "engine/core/cloud.h"
#include "engine/core/rng.h"
#include "robot/robot.h"

namespace affmap::robot::replay {

struct ReplayOptions {
  enum class Order { sequential, random };
  /// Scenes in file order (cycling) or drawn at random (seeded).
  Order order = Order::sequential;
  std::uint64_t seed = 0;
  /// How far a pushed object moves, metres (away from the camera). Range (0, 0.5].
  float push_distance = 0.05f;
  /// Labels ≥ this are objects; below it (but > 0) is the support (mOSD: 1–9
  /// table, 20–29 first object, ...). Range ≥ 1.
  std::uint32_t object_label_min = 20;
  /// Labels in one group of this size belong to one object (mOSD: a decade
  /// per object, parts inside it). Range ≥ 1.
  std::uint32_t object_label_group = 10;
  /// A target farther than this from every recorded point is unreachable
  /// (nothing there to touch), metres. Range (0, 0.2].
  float target_radius = 0.015f;
  /// Reach of the arm from the camera origin, metres. Range (0, 10].
  float reach = 1.6f;

  /// @throw affmap::Error naming the field and value
  void validate() const;
};

class ReplayRobot final : public Robot {
 public:
  /// @param scenes labelled clouds (Cloud::labels one per point), at least one
  /// @throw affmap::Error on invalid options, no scene, or a scene without labels
  ReplayRobot(std::vector<core::Cloud> scenes, ReplayOptions options = {});

  /// The next recorded scene; right after an executed or failed action, the
  /// current scene as the action left it instead.
  core::Observation observe() override;

  /// Push only (press and lift fail with a reason): the object under the
  /// target moves push_distance away from the camera; a push on the support
  /// changes nothing. Unreachable when no recorded point lies within
  /// target_radius of the target, or the target is beyond reach.
  core::Outcome execute(const core::Action& action) override;

  std::string name() const override { return "replay"; }

  /// {"index", "started", "clock", "rng"}: where the replay is in its scenes.
  nlohmann::json state() const override;
  /// @throw affmap::Error on a malformed state or an index beyond the scenes
  void restore_state(const nlohmann::json& state) override;

  /// Per-point truth of "push" from a replayed cloud's labels: objects afford it.
  std::vector<std::uint8_t> push_truth(const std::vector<std::uint32_t>& labels) const;

 private:
  std::vector<core::Cloud> scenes_;
  ReplayOptions options_;
  core::Rng rng_;
  std::size_t index_ = 0;
  bool started_ = false;
  core::Cloud current_;
  bool after_pending_ = false;
  double clock_ = 0.0;
};

}  // namespace affmap::robot::replay
