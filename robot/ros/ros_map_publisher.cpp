#include "robot/ros/ros_map_publisher.h"

#include <map>
#include <mutex>

#include <geometry_msgs/PointStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>

#include "engine/core/error.h"
#include "robot/ros/message_conversion.h"
#include "robot/ros/ros_node.h"

namespace affmap::robot::ros {

struct RosMapPublisher::Impl {
  std::string prefix;
  ::ros::NodeHandle nh;
  std::mutex mutex;  // guards maps (publishers are made on first use)
  std::map<std::string, ::ros::Publisher> maps;
  ::ros::Publisher target;
};

namespace {

::ros::Time ros_time(double stamp) { return stamp > 0.0 ? ::ros::Time(stamp) : ::ros::Time::now(); }

}  // namespace

RosMapPublisher::RosMapPublisher(const std::string& prefix, const std::string& node_name,
                                 double master_timeout) {
  if (prefix.empty() || prefix.find(' ') != std::string::npos) {
    throw Error("map topic prefix must be a ROS name without spaces, got \"" + prefix + "\"");
  }
  start_node(node_name, master_timeout);
  impl_ = std::make_unique<Impl>();
  impl_->prefix = prefix.back() == '/' ? prefix.substr(0, prefix.size() - 1) : prefix;
  impl_->target = impl_->nh.advertise<geometry_msgs::PointStamped>(topic("target"), 1, true);
}

RosMapPublisher::~RosMapPublisher() = default;

std::string RosMapPublisher::topic(const std::string& map) const { return impl_->prefix + "/" + map; }

void RosMapPublisher::publish_map(const std::string& map, const std::vector<Eigen::Vector3f>& positions,
                                  const std::vector<core::Rgb>& colours, const std::vector<float>& weights,
                                  const std::string& frame_id, double stamp) {
  const bool name_ok = !map.empty() && map != "target" && std::all_of(map.begin(), map.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
  if (!name_ok) throw Error("map name \"" + map + "\": use lower-case letters, digits and '_' (not \"target\")");
  sensor_msgs::PointCloud2 message = map_to_message(positions, colours, weights);
  message.header.frame_id = frame_id;
  message.header.stamp = ros_time(stamp);
  ::ros::Publisher publisher;
  {
    const std::lock_guard<std::mutex> lock(impl_->mutex);
    auto it = impl_->maps.find(map);
    if (it == impl_->maps.end()) {
      it = impl_->maps.emplace(map, impl_->nh.advertise<sensor_msgs::PointCloud2>(topic(map), 1, true)).first;
    }
    publisher = it->second;
  }
  publisher.publish(message);
}

bool RosMapPublisher::watched(const std::string& map) const {
  ::ros::Publisher publisher;
  {
    const std::lock_guard<std::mutex> lock(impl_->mutex);
    auto it = impl_->maps.find(map);
    if (it == impl_->maps.end()) return false;
    publisher = it->second;
  }
  return publisher.getNumSubscribers() > 0;
}

void RosMapPublisher::publish_target(const Eigen::Vector3f& target, const std::string& frame_id, double stamp) {
  geometry_msgs::PointStamped message;
  message.header.frame_id = frame_id;
  message.header.stamp = ros_time(stamp);
  message.point.x = target.x();
  message.point.y = target.y();
  message.point.z = target.z();
  impl_->target.publish(message);
}

}  // namespace affmap::robot::ros
