#include "robot/ros/bag_recorder.h"

#include <mutex>
#include <vector>

#include <affmap_msgs/PrimitiveAction.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Header.h>
#include <tf2_msgs/TFMessage.h>

#include "engine/core/error.h"
#include "robot/ros/ros_node.h"
#include "robot/ros/ros_robot.h"

namespace affmap::robot::ros {

struct BagRecorder::Impl {
  rosbag::Bag bag;
  ::ros::CallbackQueue queue;
  ::ros::NodeHandle nh;
  std::vector<::ros::Subscriber> subscribers;
  std::unique_ptr<::ros::AsyncSpinner> spinner;
  mutable std::mutex mutex;  // guards bag writes, counts and `open`
  Counts counts;
  bool open = false;

  template <class M>
  void subscribe(const std::string& topic, std::uint32_t queue_size, std::uint64_t Counts::*count) {
    subscribers.push_back(nh.subscribe<M>(
        topic, queue_size,
        [this, topic, count](const ::ros::MessageEvent<M const>& event) {
          const std::lock_guard<std::mutex> lock(mutex);
          if (!open) return;
          bag.write(topic, event.getReceiptTime(), *event.getConstMessage());
          ++(counts.*count);
        },
        ::ros::VoidConstPtr(), ::ros::TransportHints().tcpNoDelay()));
  }
};

BagRecorder::BagRecorder(const RosOptions& options, const std::string& path) {
  options.validate();
  start_node(options.node_name + "_recorder", options.master_timeout);
  impl_ = std::make_unique<Impl>();  // its NodeHandle needs the node started
  Impl& i = *impl_;
  try {
    i.bag.open(path, rosbag::bagmode::Write);
  } catch (const rosbag::BagException& e) {
    throw Error("cannot write the bag " + path + ": " + e.what());
  }
  i.open = true;
  i.nh.setCallbackQueue(&i.queue);
  i.subscribe<sensor_msgs::PointCloud2>(options.cloud_topic, 4, &Counts::clouds);
  if (!options.image_topic.empty()) i.subscribe<sensor_msgs::Image>(options.image_topic, 4, &Counts::images);
  if (!options.joint_states_topic.empty()) {
    i.subscribe<sensor_msgs::JointState>(options.joint_states_topic, 50, &Counts::joint_states);
  }
  i.subscribe<affmap_msgs::PrimitiveActionGoal>(options.action + "/goal", 10, &Counts::goals);
  i.subscribe<affmap_msgs::PrimitiveActionResult>(options.action + "/result", 10, &Counts::results);
  i.subscribe<tf2_msgs::TFMessage>("/tf", 100, &Counts::tf);
  i.subscribe<tf2_msgs::TFMessage>("/tf_static", 10, &Counts::tf);
  i.subscribe<std_msgs::Header>(observed_topic(options), 10, &Counts::observed);
  i.spinner = std::make_unique<::ros::AsyncSpinner>(1, &i.queue);
  i.spinner->start();
}

BagRecorder::~BagRecorder() {
  if (impl_) close();
}

BagRecorder::Counts BagRecorder::counts() const {
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->counts;
}

void BagRecorder::close() {
  Impl& i = *impl_;
  if (i.spinner) i.spinner->stop();
  for (::ros::Subscriber& s : i.subscribers) s.shutdown();
  const std::lock_guard<std::mutex> lock(i.mutex);
  if (i.open) i.bag.close();
  i.open = false;
}

}  // namespace affmap::robot::ros
