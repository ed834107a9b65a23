// Latency from a cloud's publication to the moment RosRobot::observe() hands
// it to the run (where segmentation starts), across processes (TCP over
// loopback, as between a robot's driver and affmap): one process publishes
// 512 × 424 clouds at --rate Hz, stamped when published; the other observes
// and prints the median and 95th percentile over --count clouds. Needs a
// master (ROS_MASTER_URI).
//   ros_latency_bench --publish [--rate 30]     (until killed)
//   ros_latency_bench [--count 100]

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>

#include "robot/ros/message_conversion.h"
#include "robot/ros/ros_node.h"
#include "robot/ros/ros_robot.h"

using namespace affmap;

int main(int argc, char** argv) {
  double rate = 30.0;
  int count = 100;
  bool publish = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--publish") publish = true;
    if (arg == "--rate" && i + 1 < argc) rate = std::stod(argv[++i]);
    if (arg == "--count" && i + 1 < argc) count = std::stoi(argv[++i]);
  }
  robot::ros::start_node(publish ? "affmap_latency_publisher" : "affmap_latency_bench", 5.0);
  robot::ros::RosOptions options;
  options.cloud_topic = "/bench/points";
  options.image_topic = "";
  options.joint_states_topic = "";
  options.base_frame = "camera";
  if (!publish) {
    robot::ros::RosRobot robot(options);
    std::vector<double> latencies;
    std::uint64_t seen = robot.stats().clouds_received;
    while (static_cast<int>(latencies.size()) < count) {
      while (robot.stats().clouds_received == seen) std::this_thread::sleep_for(std::chrono::microseconds(200));
      seen = robot.stats().clouds_received;
      const core::Observation o = robot.observe();
      latencies.push_back((ros::Time::now().toSec() - o.stamp) * 1000.0);
    }
    std::sort(latencies.begin(), latencies.end());
    const auto stats = robot.stats();
    std::printf("cloud published -> segmentation start (512x424, another process): median %.1f ms, p95 %.1f ms, "
                "max %.1f ms over %d clouds; %llu received, %llu observed\n",
                latencies[latencies.size() / 2], latencies[latencies.size() * 95 / 100], latencies.back(), count,
                static_cast<unsigned long long>(stats.clouds_received),
                static_cast<unsigned long long>(stats.clouds_observed));
    return 0;
  }
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<sensor_msgs::PointCloud2>(options.cloud_topic, 1);

  core::Cloud cloud;
  cloud.width = 512;
  cloud.height = 424;
  cloud.frame_id = "camera";
  cloud.points.resize(512 * 424);
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    cloud.points[i].x = 0.001f * (i % 512);
    cloud.points[i].y = 0.001f * (i / 512);
    cloud.points[i].z = 1.0f;
  }
  sensor_msgs::PointCloud2 message = robot::ros::cloud_to_message(cloud);
  ros::WallRate r(rate);
  while (ros::ok()) {
    message.header.stamp = ros::Time::now();
    pub.publish(message);
    r.sleep();
  }
  return 0;
}
