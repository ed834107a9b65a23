#include "robot/sim/sim_options.h"

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/options_json.h"

namespace affmap::robot::sim {
namespace {

using core::show;

}  // namespace

void SimOptions::validate() const {
  if (!(pacing >= 0.0 && pacing <= 10.0)) {
    throw Error("sim option pacing must be in [0, 10], got " + show(pacing));
  }
  if (!(frame_period > 0.0 && frame_period <= 10.0)) {
    throw Error("sim option frame_period must be in (0, 10], got " + show(frame_period));
  }
  if (truth_budget < 0 || truth_budget > 100000) {
    throw Error("sim option truth_budget must be in [0, 100000], got " + std::to_string(truth_budget));
  }
  kinect.validate();
  physics.validate();
}

SimOptions sim_options_from_json(const nlohmann::json& json) {
  if (!json.is_object()) throw Error("sim options must be a JSON object");
  SimOptions o;
  for (const auto& [key, value] : json.items()) {
    if (key == "seed") {
      if (!value.is_number_unsigned()) throw Error("sim option seed must be a non-negative integer");
      o.seed = value.get<std::uint64_t>();
    } else if (key == "pacing" || key == "frame_period") {
      if (!value.is_number()) throw Error("sim option " + key + " must be a number");
      (key == "pacing" ? o.pacing : o.frame_period) = value.get<double>();
    } else if (key == "truth_budget") {
      if (!value.is_number_integer()) throw Error("sim option truth_budget must be an integer");
      const auto n = value.get<long long>();
      if (n < 0 || n > 100000) throw Error("sim option truth_budget must be in [0, 100000], got " + std::to_string(n));
      o.truth_budget = static_cast<int>(n);
    } else if (key == "kinect") {
      o.kinect = kinect_options_from_json(value);
    } else if (key == "physics") {
      o.physics = physics_options_from_json(value);
    } else {
      throw Error("unknown sim option \"" + key + "\" (seed, pacing, frame_period, truth_budget, kinect, physics)");
    }
  }
  o.validate();
  return o;
}

}  // namespace affmap::robot::sim
