#pragma once
/// @file
/// The simulated world: objects, the screen's state, the workspace and what
/// happens to objects that leave it.

#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "engine/core/image.h"
#include "robot/sim/scene_object.h"

namespace affmap::robot::sim {

/// What the experimenter does with an object that left the workspace.
/// `random_free`: puts it back upright at a random free place in the
/// workspace (seeded). `leave`: leaves it where it fell.
enum class ResetPolicy { random_free, leave };
std::string_view to_string(ResetPolicy policy);

/// The screen's status rectangle: `idle` colour, `active` colour for
/// `active_seconds` (simulated) after a cap is pressed.
struct ScreenSpec {
  core::Rgb idle{210, 30, 30};
  core::Rgb active{30, 200, 60};
  double active_seconds = 5.0;
};

/// The region of the table where objects stay (world x, y, metres).
struct Workspace {
  Eigen::Vector2f min{0.42f, -0.58f};
  Eigen::Vector2f max{0.72f, 0.58f};
  bool contains(const Eigen::Vector2f& xy) const {
    return (xy.array() >= min.array()).all() && (xy.array() <= max.array()).all();
  }
};

struct Scene {
  std::string name;
  std::vector<SceneObject> objects;
  ScreenSpec screen;
  Workspace workspace;
  ResetPolicy reset_policy = ResetPolicy::random_free;
  /// Simulated time until which the screen shows `active`, seconds.
  double screen_active_until = -std::numeric_limits<double>::infinity();

  /// Index of the object named `name`, or -1.
  int find(std::string_view name) const;
  /// Colour of status parts at simulated time `time`.
  core::Rgb status_colour(double time) const {
    return time < screen_active_until ? screen.active : screen.idle;
  }
  /// Whether object `above` rests (directly or through a pile) on `below`.
  bool rests_on(int above, int below) const;
  /// Indices of the objects resting, directly or not, on object i.
  std::vector<int> riders(int i) const;
  /// Checks that no two objects interpenetrate by more than `tolerance`
  /// metres on every axis of their parts' bounding boxes (objects of one
  /// pile excepted).
  /// @throw affmap::Error naming both objects
  void check_no_overlap(float tolerance = 0.002f) const;
};

}  // namespace affmap::robot::sim
