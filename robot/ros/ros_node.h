#pragma once
/// @file
/// The process's one ROS node: roscpp allows a single ros::init per process,
/// shared by RosRobot, RosMapPublisher and the bag commands.

#include <string>

namespace affmap::robot::ros {

/// Initialises roscpp once (node `name`, made unique; no SIGINT handler: the
/// application owns its signals), waits up to `master_timeout` seconds for
/// the master and starts the node. Later calls only check the master.
/// Reads ROS_MASTER_URI, ROS_IP / ROS_HOSTNAME from the environment.
/// @throw affmap::Error naming the master's URI when it does not answer
void start_node(const std::string& name, double master_timeout);

/// The master's URI as this process sees it.
std::string master_uri();

}  // namespace affmap::robot::ros
