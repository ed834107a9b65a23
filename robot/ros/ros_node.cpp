#include "robot/ros/ros_node.h"

#include <chrono>
#include <mutex>
#include <thread>

#include <ros/master.h>
#include <ros/ros.h>

#include "engine/core/error.h"

namespace affmap::robot::ros {

void start_node(const std::string& name, double master_timeout) {
  static std::mutex mutex;  // guards ros::init (one node per process, several runs may start)
  const std::lock_guard<std::mutex> lock(mutex);
  if (!::ros::isInitialized()) {
    ::ros::M_string remappings;
    ::ros::init(remappings, name,
                ::ros::init_options::NoSigintHandler | ::ros::init_options::AnonymousName);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(master_timeout);
  while (!::ros::master::check()) {
    if (std::chrono::steady_clock::now() > deadline) {
      throw Error("the ROS master at " + master_uri() + " does not answer (waited " +
                  std::to_string(master_timeout) + " s): start roscore or set ROS_MASTER_URI");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!::ros::isStarted()) ::ros::start();
}

std::string master_uri() {
  return ::ros::isInitialized() ? ::ros::master::getURI() : std::string("(ROS not initialised)");
}

}  // namespace affmap::robot::ros
