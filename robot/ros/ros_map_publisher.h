#pragma once
/// @file
/// A live run's maps out to RViz: the relevance, choice and affordances maps
/// as sensor_msgs/PointCloud2 (x, y, z, rgb, intensity = the weight) and
/// the chosen target as geometry_msgs/PointStamped. No server types here:
/// the caller hands over plain points, colours and weights.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/image.h"

namespace affmap::robot::ros {

/// Topics, under `prefix` (RosOptions::map_topic_prefix, default /affmap):
///   PREFIX/<map>    sensor_msgs/PointCloud2, latched, e.g. /affmap/relevance
///   PREFIX/target   geometry_msgs/PointStamped, latched
/// Thread-safe: publish_*() may be called from any thread (roscpp queues
/// one message per topic and sends it from its own threads).
class RosMapPublisher {
 public:
  /// Starts the node if needed (ros_node.h).
  /// @throw affmap::Error when the master does not answer or the prefix is not a ROS name
  explicit RosMapPublisher(const std::string& prefix = "/affmap", const std::string& node_name = "affmap",
                           double master_timeout = 5.0);
  ~RosMapPublisher();
  RosMapPublisher(const RosMapPublisher&) = delete;
  RosMapPublisher& operator=(const RosMapPublisher&) = delete;

  /// Publishes one map on PREFIX/<map> (map: lower-case letters, digits and
  /// '_', e.g. "relevance", "choice", "affordances"; its publisher is made on
  /// first use). Points (metres, in `frame_id`, e.g. the cloud's camera
  /// frame), one colour and one weight each.
  /// @param stamp seconds (ROS time), e.g. the observation's stamp; 0: now
  /// @throw affmap::Error on a bad map name or when the sizes differ
  void publish_map(const std::string& map, const std::vector<Eigen::Vector3f>& positions,
                   const std::vector<core::Rgb>& colours, const std::vector<float>& weights,
                   const std::string& frame_id, double stamp = 0.0);

  /// Publishes the chosen target on PREFIX/target.
  void publish_target(const Eigen::Vector3f& target, const std::string& frame_id, double stamp = 0.0);

  /// Whether anyone subscribes to PREFIX/<map> now (false before its first
  /// publish_map()).
  bool watched(const std::string& map) const;

  /// Full topic name of a map ("PREFIX/map").
  std::string topic(const std::string& map) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace affmap::robot::ros
