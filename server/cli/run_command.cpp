#include "server/cli/run_command.h"

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "engine/core/error.h"
#include "server/live/rviz_maps.h"
#include "server/run/headless.h"
#include "server/run/open_run.h"

namespace affmap::server::cli {
namespace {

struct RunArgs {
  std::string config;
  std::string robot = "sim";
  std::int64_t iterations = 0;
  std::int64_t seed = -1;
  std::string out;
  std::vector<std::string> requires_;
  std::string db;
  std::vector<std::string> tags;
  std::int64_t resume = 0;
  std::string strategy;
  std::int64_t metrics_every = 0;
};

// A headless run's options as the command line gives them: over ROS, its
// maps go to RViz too.
HeadlessOptions command_line_options() {
  HeadlessOptions options;
  options.listeners.push_back([](const OpenedRun& opened) -> std::unique_ptr<RunListener> {
    return live::rviz_maps_for(opened.robot(), opened.id().value_or(0), opened.requirements());
  });
  return options;
}

void run_headless(const RunArgs& args) {
  HeadlessOptions options = command_line_options();
  options.db_path = args.db;
  options.tags = args.tags;
  if (args.resume > 0) {
    if (args.db.empty()) throw Error("--resume needs --db, the store the run is in");
    const ReplicationResult result = resume_run(args.db, args.resume, args.iterations, args.out, options);
    if (result.status != "finished") throw Error(result.error);
    spdlog::info("run {}: finished at iteration {}; files in {}", args.resume, result.iterations, args.out);
    return;
  }
  if (args.config.empty()) throw Error("--config is required (or --resume ID with --db)");
  engine::explore::ExperimentConfig config = engine::explore::load_experiment(args.config);
  if (args.iterations > 0) config.iterations = args.iterations;
  if (args.metrics_every > 0) config.metrics_every = args.metrics_every;
  // Only the strategy: the rest of the config's exploration (coverage...) stays.
  if (!args.strategy.empty()) {
    config.exploration.strategy =
        args.strategy == "random" ? engine::explore::Strategy::random : engine::explore::Strategy::cmm;
  }
  if (args.seed >= 0) {
    config.seed = static_cast<std::uint64_t>(args.seed);
    config.classifier.seed = config.seed_for("classifier");
  }
  for (const std::string& r : args.requires_) {
    const auto eq = r.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == r.size()) {
      throw Error("--require takes NAME=FILE, got \"" + r + "\"");
    }
    // Relative to where the command runs, not to the config.
    config.requirements[r.substr(0, eq)] = {
        {"model", std::filesystem::absolute(r.substr(eq + 1)).string()}};
  }
  config.validate();
  const RobotChoice robot = parse_robot_choice(args.robot);
  const std::string base = std::filesystem::path(args.config).parent_path().string();
  spdlog::info("{}: {} iterations, seed {}, output in {}", config.name, config.iterations,
               config.seed, args.out);
  const ReplicationResult result = run_to_folder(config, robot, base, args.out, options);
  if (result.status != "finished") throw Error(result.error);
  spdlog::info("{}: finished {} iterations; files in {}", config.name, result.iterations, args.out);
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand(
      "run", "Run one replication of an experiment headless: metrics.csv, samples.csv, run.json, "
             "maps and plots in --out");
  cmd->add_option("--config", args->config, "experiment preset (configs/experiments/*.json)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--robot", args->robot, "sim, replay:DIR (a folder of labelled PCD files), or ros[:CONFIG] (a robot over ROS1; CONFIG default configs/ros/pr2.json)")
      ->capture_default_str();
  cmd->add_option("--iterations", args->iterations, "interactions (default: the config's)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", args->seed, "seed of the run (default: the config's)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", args->out, "output folder (created)")->required();
  cmd->add_option("--require", args->requires_,
                  "model of a required affordance, NAME=FILE (model state or run.json); e.g. "
                  "--require push=runs/push/run.json for lift");
  cmd->add_option("--strategy", args->strategy, "cmm (the seed paper's) or random (the baseline)")
      ->check(CLI::IsMember({"cmm", "random"}));
  cmd->add_option("--metrics-every", args->metrics_every,
                  "take the ground truth and the metrics at every N-th iteration and the last (default: the "
                  "config's metrics_every, 1); what the run learns is the same")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--db", args->db, "record the run in this store (SQLite; created if absent)");
  cmd->add_option("--tag", args->tags, "tag of the run in the store (repeatable)");
  cmd->add_option("--resume", args->resume, "continue stored run ID from --db (to --iterations in all)")
      ->check(CLI::PositiveNumber);
  cmd->callback([args] { run_headless(*args); });
}

void add_runs_resume_command(CLI::App& app) {
  CLI::App* runs = app.get_subcommand("runs");
  auto id = std::make_shared<std::int64_t>(0);
  auto iterations = std::make_shared<std::int64_t>(0);
  auto out = std::make_shared<std::string>();
  CLI::App* resume = runs->add_subcommand(
      "resume", "Continue a stopped, failed or interrupted run exactly where its last stored "
                "iteration ended (classifier, generators, counters, robot state)");
  resume->add_option("id", *id, "the run")->required()->check(CLI::PositiveNumber);
  resume->add_option("--iterations", *iterations, "iterations in all (default: the run's)")
      ->check(CLI::Range(1, 100000));
  resume->add_option("--out", *out,
                     "folder of the run's files, appended to (default: the folder it was started with, "
                     "else run-ID here)");
  resume->callback([runs, id, iterations, out] {
    const std::string db = runs->get_option("--db")->as<std::string>();
    const ReplicationResult result = resume_run(db, *id, *iterations, *out, command_line_options());
    if (result.status != "finished") throw Error(result.error);
    spdlog::info("run {}: finished at iteration {}; files in {}", *id, result.iterations, result.dir);
  });
}

}  // namespace affmap::server::cli
