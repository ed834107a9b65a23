#pragma once
/// @file
/// `affmap bag record`: record a robot session over ROS into a bag
/// (robot/ros/bag_recorder.h), replayed with `--robot bag:FILE`.

#include <CLI/App.hpp>

namespace affmap::server::cli {

void add_bag_command(CLI::App& app);

}  // namespace affmap::server::cli
