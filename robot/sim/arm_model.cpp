#include "robot/sim/arm_model.h"

#include <cstdio>

namespace affmap::robot::sim {

Eigen::Vector3f ArmModel::shoulder(core::Arm arm) const {
  return (arm == core::Arm::left ? options_.left_shoulder : options_.right_shoulder).cast<float>();
}

std::string ArmModel::out_of_reach(core::Arm arm,
                                   const std::vector<Eigen::Vector3f>& waypoints) const {
  const Eigen::Vector3f s = shoulder(arm);
  for (const Eigen::Vector3f& p : waypoints) {
    const double d = (p - s).norm();
    if (d < options_.min_reach || d > options_.max_reach) {
      char text[160];
      std::snprintf(text, sizeof text,
                    "%s arm: waypoint (%.3f, %.3f, %.3f) is %.3f m from the shoulder "
                    "(reach %.2f..%.2f m)",
                    std::string(core::to_string(arm)).c_str(), p.x(), p.y(), p.z(), d,
                    options_.min_reach, options_.max_reach);
      return text;
    }
  }
  return {};
}

ArmChoice ArmModel::choose(core::Arm requested, const Eigen::Vector3f& target,
                           const std::vector<Eigen::Vector3f>& waypoints) const {
  ArmChoice choice;
  if (requested != core::Arm::automatic) {
    choice.reason = out_of_reach(requested, waypoints);
    if (choice.reason.empty()) choice.arm = requested;
    return choice;
  }
  const core::Arm first = target.y() >= 0.0f ? core::Arm::left : core::Arm::right;
  const core::Arm second = first == core::Arm::left ? core::Arm::right : core::Arm::left;
  const std::string why_first = out_of_reach(first, waypoints);
  if (why_first.empty()) {
    choice.arm = first;
    return choice;
  }
  const std::string why_second = out_of_reach(second, waypoints);
  if (why_second.empty()) {
    choice.arm = second;
    return choice;
  }
  choice.reason = why_first + "; " + why_second;
  return choice;
}

}  // namespace affmap::robot::sim
