#include "robot/sim/sim_options.h"

#include <string>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/options_json.h"

namespace affmap::robot::sim {

void SimOptions::validate() const {
  core::check_range("sim", "pacing", pacing, 0.0, 10.0);
  core::check_range("sim", "frame_period", frame_period, 0.0, 10.0, core::LowerBound::open);
  core::check_range("sim", "truth_budget", truth_budget, 0, 100000);
  kinect.validate();
  physics.validate();
}

TruthAt truth_at_from_string(const std::string& text) {
  if (text == "points") return TruthAt::points;
  if (text == "targets") return TruthAt::targets;
  throw Error("sim option truth_at must be \"points\" or \"targets\", got \"" + text + "\"");
}

const char* to_string(TruthAt at) { return at == TruthAt::targets ? "targets" : "points"; }

SimOptions sim_options_from_json(const nlohmann::json& json) {
  SimOptions o;
  core::read_options(
      json, "sim",
      {{"seed", &o.seed},
       {"pacing", &o.pacing},
       {"frame_period", &o.frame_period},
       {"truth_budget", core::OptionField::Integer{&o.truth_budget, 0, 100000}},
       {"truth_at", core::OptionField::Named{[&](const std::string& text) { o.truth_at = truth_at_from_string(text); }}}},
      [&](const std::string& key, const nlohmann::json& value) {
        if (key == "kinect") o.kinect = kinect_options_from_json(value);
        else if (key == "physics") o.physics = physics_options_from_json(value);
        else return false;
        return true;
      },
      "", "seed, pacing, frame_period, truth_budget, truth_at, kinect, physics");
  o.validate();
  return o;
}

}  // namespace affmap::robot::sim
