// SimRobot's state to and from JSON (resuming a run exactly).

#include <cmath>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "robot/sim/sim_robot.h"

namespace affmap::robot::sim {
namespace {

using nlohmann::json;

json pose_to_json(const Eigen::Isometry3f& pose) {
  json m = json::array();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) m.push_back(pose.matrix()(r, c));
  }
  return m;
}

Eigen::Isometry3f pose_from_json(const json& m, const std::string& where) {
  if (!m.is_array() || m.size() != 12) throw Error("sim state: " + where + " must be 12 numbers");
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      const json& v = m[static_cast<std::size_t>(r * 4 + c)];
      if (!v.is_number()) throw Error("sim state: " + where + " must be 12 numbers");
      pose.matrix()(r, c) = v.get<float>();
    }
  }
  return pose;
}

const json& field(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) throw Error(std::string("sim state: missing field \"") + key + "\"");
  return j.at(key);
}

}  // namespace

json SimRobot::state() const {
  json objects = json::array();
  for (const SceneObject& object : scene_.objects) {
    objects.push_back({{"name", object.name},
                       {"pose", pose_to_json(object.pose)},
                       {"support", object.support >= 0 ? json(scene_.objects[object.support].name) : json()}});
  }
  const bool active = std::isfinite(scene_.screen_active_until);
  return {{"time", time_},
          {"frame", frame_},
          {"rng", rng_.state()},
          {"gripper_opening", last_opening_},
          {"reset_pending", reset_pending_},
          {"screen_active_until", active ? json(scene_.screen_active_until) : json()},
          {"objects", objects}};
}

void SimRobot::restore_state(const json& state) {
  const json& objects = field(state, "objects");
  if (!objects.is_array() || objects.size() != scene_.objects.size()) {
    throw Error("sim state: \"objects\" must list the scene's " + std::to_string(scene_.objects.size()) + " objects");
  }
  Scene scene = scene_;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const json& name = field(objects[i], "name");
    if (!name.is_string() || name.get<std::string>() != scene.objects[i].name) {
      throw Error("sim state: object " + std::to_string(i) + " must be \"" + scene.objects[i].name + "\", got " +
                  name.dump());
    }
    scene.objects[i].pose = pose_from_json(field(objects[i], "pose"), "pose of \"" + scene.objects[i].name + "\"");
    const json& support = field(objects[i], "support");
    scene.objects[i].support = support.is_string() ? scene.find(support.get<std::string>()) : -1;
    if (support.is_string() && scene.objects[i].support < 0) {
      throw Error("sim state: support of \"" + scene.objects[i].name + "\" names no object: " + support.dump());
    }
  }
  const json& until = field(state, "screen_active_until");
  scene.screen_active_until = until.is_number() ? until.get<double>() : -std::numeric_limits<double>::infinity();
  const json& time = field(state, "time");
  const json& frame = field(state, "frame");
  const json& rng = field(state, "rng");
  const json& opening = field(state, "gripper_opening");
  if (!time.is_number() || !frame.is_number_unsigned() || !rng.is_number_unsigned() || !opening.is_number()) {
    throw Error("sim state: time and gripper_opening must be numbers, frame and rng non-negative integers");
  }
  // States written before the reset waited for a look have no such field.
  const auto pending = state.find("reset_pending");
  if (pending != state.end() && !pending->is_boolean()) throw Error("sim state: reset_pending must be true or false");
  scene_ = std::move(scene);
  time_ = time.get<double>();
  frame_ = frame.get<std::uint64_t>();
  rng_ = internal::Rng(rng.get<std::uint64_t>());
  last_opening_ = opening.get<double>();
  reset_pending_ = pending != state.end() && pending->get<bool>();
  ++world_version_;
}

}  // namespace affmap::robot::sim
