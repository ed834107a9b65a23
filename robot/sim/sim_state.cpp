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

const json& field(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) throw Error(std::string("sim state: missing field \"") + key + "\"");
  return j.at(key);
}

}  // namespace

json SimRobot::state() const {
  json objects = json::array();
  for (const SceneObject& object : scene_.objects) objects.push_back(object.name);
  const bool active = std::isfinite(scene_.screen_active_until);
  return {{"time", time_},
          {"frame", frame_},
          {"rng", rng_.state()},
          {"gripper_opening", last_opening_},
          {"reset_pending", reset_pending_},
          {"put_back", put_back_},
          {"screen_active_until", active ? json(scene_.screen_active_until) : json()},
          {"objects", objects},
          {"physics", world_.state()},
          {"truth", truth_.state()}};
}

void SimRobot::restore_state(const json& state) {
  const json& objects = field(state, "objects");
  if (!objects.is_array() || objects.size() != scene_.objects.size()) {
    throw Error("sim state: \"objects\" must list the scene's " + std::to_string(scene_.objects.size()) + " objects");
  }
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (!objects[i].is_string() || objects[i].get<std::string>() != scene_.objects[i].name) {
      throw Error("sim state: object " + std::to_string(i) + " must be \"" + scene_.objects[i].name + "\", got " +
                  objects[i].dump());
    }
  }
  const json& until = field(state, "screen_active_until");
  const json& time = field(state, "time");
  const json& frame = field(state, "frame");
  const json& rng = field(state, "rng");
  const json& opening = field(state, "gripper_opening");
  const json& pending = field(state, "reset_pending");
  if (!time.is_number() || !frame.is_number_unsigned() || !rng.is_number_unsigned() || !opening.is_number()) {
    throw Error("sim state: time and gripper_opening must be numbers, frame and rng non-negative integers");
  }
  if (!pending.is_boolean()) throw Error("sim state: reset_pending must be true or false");
  std::vector<std::size_t> put_back;  // absent in states saved before it existed
  if (state.contains("put_back")) {
    const json& list = state.at("put_back");
    if (!list.is_array()) throw Error("sim state: put_back must be a list of object indices");
    for (const json& i : list) {
      if (!i.is_number_unsigned() || i.get<std::size_t>() >= scene_.objects.size()) {
        throw Error("sim state: put_back must list indices of the scene's objects, got " + i.dump());
      }
      put_back.push_back(i.get<std::size_t>());
    }
  }
  if (!until.is_null() && !until.is_number()) throw Error("sim state: screen_active_until must be a number or null");
  // Both checked before either changes anything.
  World world = world_;
  world.restore(field(state, "physics"));
  truth_.restore(field(state, "truth"));  // parses everything before it changes anything
  world_ = world;
  world_.write_poses(scene_);
  scene_.screen_active_until = until.is_number() ? until.get<double>() : -std::numeric_limits<double>::infinity();
  time_ = time.get<double>();
  frame_ = frame.get<std::uint64_t>();
  rng_ = internal::Rng(rng.get<std::uint64_t>());
  last_opening_ = opening.get<double>();
  reset_pending_ = pending.get<bool>();
  put_back_ = std::move(put_back);
  ++world_version_;
}

}  // namespace affmap::robot::sim
