#pragma once
/// @file
/// The scene file of a generated scene, written as the hand-made ones are:
/// one object a block, one part a line (format in scene_json.h).

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "robot/sim/internal/thing.h"

namespace affmap::robot::sim::internal {

/// @param workspace where objects stay (world xy, metres)
/// @param objects fixed ones first, then the movable ones (each after what it stands on)
std::string scene_text(const std::string& name, const Eigen::AlignedBox2f& workspace,
                       const std::vector<Placed>& objects);

}  // namespace affmap::robot::sim::internal
