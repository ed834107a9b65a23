#pragma once
/// @file
/// The workspace crop: keep the points inside an axis-aligned box of the
/// camera frame (the table in front of the robot), drop missing returns.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "engine/core/cloud.h"

namespace affmap::engine::perception {

/// Axis-aligned box in the cloud's frame, metres, bounds inclusive. The
/// defaults keep everything a Kinect can see (0.3–3.5 m in front of it).
struct WorkspaceBox {
  Eigen::Vector3f min{-3.0f, -3.0f, 0.3f};
  Eigen::Vector3f max{3.0f, 3.0f, 3.5f};

  /// @throw affmap::Error when a bound is not finite or min > max on an axis,
  ///        naming the axis and values
  void validate() const;
  bool contains(const core::Point& p) const {
    return p.valid() && p.x >= min.x() && p.x <= max.x() && p.y >= min.y() && p.y <= max.y() &&
           p.z >= min.z() && p.z <= max.z();
  }
};

/// {"min":[x,y,z],"max":[x,y,z]}
nlohmann::json to_json(const WorkspaceBox& box);
/// Reads the keys present over the defaults, then validates.
/// @throw affmap::Error on an unknown key, a value that is not 3 numbers, or
///        an invalid box, naming the key
WorkspaceBox workspace_from_json(const nlohmann::json& json);

/// Same size and organisation as `cloud` (indices stay valid): points outside
/// the box become missing (NaN coordinates, colour kept). Labels are kept.
/// @throw affmap::Error when the cloud or the box is invalid
core::Cloud crop(const core::Cloud& cloud, const WorkspaceBox& box);

/// The valid points only, as an unorganised cloud (height 1), in order.
/// `indices`, when not null, receives each output point's index in `cloud`.
/// @throw affmap::Error when the cloud is inconsistent
core::Cloud remove_invalid(const core::Cloud& cloud, std::vector<std::uint32_t>* indices = nullptr);

}  // namespace affmap::engine::perception
