#include "server/cli/bag_command.h"

#include <csignal>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "engine/core/error.h"
#include "robot/ros/bag_recorder.h"
#include "robot/ros/ros_options.h"

namespace affmap::server::cli {
namespace {

volatile std::sig_atomic_t interrupted = 0;

struct RecordArgs {
  std::string config;
  std::string out;
  double duration = 0.0;
  std::uint64_t max_clouds = 0;
};

void record(const RecordArgs& args) {
  const robot::ros::RosOptions options = robot::ros::load_ros_options(
      args.config.empty() ? robot::ros::default_ros_config_path() : args.config);
  robot::ros::BagRecorder recorder(options, args.out);
  interrupted = 0;
  std::signal(SIGINT, [](int) { interrupted = 1; });
  std::signal(SIGTERM, [](int) { interrupted = 1; });
  spdlog::info("recording {}, {}, {}/goal|result, tf into {} (Ctrl-C stops)", options.cloud_topic,
               options.image_topic.empty() ? "no image" : options.image_topic, options.action, args.out);
  const auto start = std::chrono::steady_clock::now();
  while (!interrupted) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (args.duration > 0.0 && elapsed >= args.duration) break;
    if (args.max_clouds > 0 && recorder.counts().clouds >= args.max_clouds) break;
  }
  recorder.close();
  const auto c = recorder.counts();
  spdlog::info("{}: {} clouds, {} images, {} joint states, {} goals, {} results, {} tf, {} observed", args.out,
               c.clouds, c.images, c.joint_states, c.goals, c.results, c.tf, c.observed);
}

}  // namespace

void add_bag_command(CLI::App& app) {
  CLI::App* bag = app.add_subcommand("bag", "Record a robot session over ROS into a bag (replay: --robot bag:FILE)");
  bag->require_subcommand(1);
  auto args = std::make_shared<RecordArgs>();
  CLI::App* cmd = bag->add_subcommand(
      "record", "Record the cloud, image, joint states, the Primitive action's goals and results, tf and "
                "the clouds a run observed, until --duration, --max-clouds or Ctrl-C");
  cmd->add_option("--config", args->config, "ROS config (default configs/ros/pr2.json)")->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "bag file to write")->required();
  cmd->add_option("--duration", args->duration, "seconds (0: until Ctrl-C)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-clouds", args->max_clouds, "stop after this many clouds (0: no limit)");
  cmd->callback([args] { record(*args); });
}

}  // namespace affmap::server::cli
