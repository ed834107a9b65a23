#pragma once
/// @file
/// Conversions between affmap's value types and ROS messages
/// (sensor_msgs/PointCloud2, Image, JointState). No PCL: the fields are read
/// and written directly, so a malformed message is reported field by field.

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>

#include "engine/core/cloud.h"
#include "engine/core/image.h"

namespace affmap::robot::ros {

/// A PointCloud2 with float32 x, y, z and a packed colour field "rgb" or
/// "rgba" (float32 or uint32, PCL's layout: 0x00RRGGBB), little-endian,
/// organised or not. Other fields are ignored.
/// @throw affmap::Error naming the field (or the size) that is missing or
///        inconsistent, when the cloud is empty, or when no point is finite
core::Cloud cloud_from_message(const sensor_msgs::PointCloud2& message);

/// A PointCloud2 with x, y, z, rgb (float32 packed), organised as `cloud` is;
/// header.frame_id = cloud.frame_id (stamp left to the caller).
sensor_msgs::PointCloud2 cloud_to_message(const core::Cloud& cloud);

/// A map for RViz: x, y, z, rgb (float32 packed) and intensity (float32,
/// the weight). All three vectors must have the same size.
/// @throw affmap::Error when the sizes differ
sensor_msgs::PointCloud2 map_to_message(const std::vector<Eigen::Vector3f>& positions,
                                        const std::vector<core::Rgb>& colours,
                                        const std::vector<float>& weights);

/// Affordance name and its per-point truth (1: affords), in field order.
using TruthFields = std::vector<std::pair<std::string, std::vector<std::uint8_t>>>;

/// Ground truth for the metrics (never the learner): one uint8 field per
/// affordance (e.g. "push", "press", "lift") per point, width × height as
/// the cloud's.
/// @throw affmap::Error when there is no field or a field's size differs from width × height
sensor_msgs::PointCloud2 truth_to_message(std::uint32_t width, std::uint32_t height, const TruthFields& fields);
/// One field of a truth message ("push", "press" or "lift").
/// @throw affmap::Error naming the missing field or the inconsistent size
std::vector<std::uint8_t> truth_from_message(const sensor_msgs::PointCloud2& message,
                                             const std::string& affordance);

/// rgb8, bgr8, rgba8 or bgra8.
/// @throw affmap::Error naming the encoding or the inconsistent size
core::Image image_from_message(const sensor_msgs::Image& message);
/// rgb8.
sensor_msgs::Image image_to_message(const core::Image& image);

/// Position of `joint` in the message, absent when the message does not name it.
/// @throw affmap::Error when the message names it without a position
std::optional<double> joint_position(const sensor_msgs::JointState& message, const std::string& joint);

}  // namespace affmap::robot::ros
