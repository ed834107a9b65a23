#include "server/cli/experiment_command.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "engine/core/error.h"
#include "server/run/affordances_figure.h"
#include "server/run/headless.h"
#include "server/run/replication_figures.h"
#include "server/run/run_files.h"
#include "server/run/scene_experiment.h"
#include "server/run/scene_set.h"

namespace affmap::server::cli {
namespace {

namespace fs = std::filesystem;
using engine::explore::ExperimentConfig;

struct ExperimentArgs {
  std::string affordances = "push,press,lift";
  int replications = 4;
  std::int64_t iterations = 300;
  std::int64_t seed = 1;
  std::string robot = "sim";
  std::string configs = std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments";
  int jobs = 0;
  std::string out;
  std::string strategy;
  std::string scenes;
};

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Runs the replications of one affordance on `jobs` threads.
std::vector<ReplicationResult> run_replications(const ExperimentConfig& base, const ExperimentArgs& args,
                                                const std::string& dir) {
  std::vector<ReplicationResult> results(static_cast<std::size_t>(args.replications));
  std::vector<std::string> errors(results.size());
  std::atomic<int> next{0};
  const RobotChoice robot = parse_robot_choice(args.robot);
  auto worker = [&] {
    for (int r = next++; r < args.replications; r = next++) {
      ExperimentConfig config = base;
      config.seed = static_cast<std::uint64_t>(args.seed + r);
      config.classifier.seed = config.seed_for("classifier");
      const std::string rep_dir = dir + "/rep" + std::to_string(r + 1);
      HeadlessOptions options;
      options.plain_progress = true;
      try {
        results[static_cast<std::size_t>(r)] = run_to_folder(config, robot, args.configs, rep_dir, options);
      } catch (const Error& e) {
        errors[static_cast<std::size_t>(r)] = e.what();
      }
    }
  };
  const int jobs = std::max(1, std::min(args.jobs, args.replications));
  std::vector<std::thread> threads;
  for (int j = 0; j < jobs; ++j) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  for (const std::string& e : errors) {
    if (!e.empty()) throw Error(e);
  }
  return results;
}

// The protocol on every scene of --scenes (server/run/scene_experiment.h).
void run_on_scenes(const ExperimentArgs& args) {
  if (args.robot != "sim") throw Error("--scenes runs on the simulator: leave --robot out (or give sim)");
  SceneExperimentOptions options;
  options.affordances = split(args.affordances);
  options.replications = args.replications;
  options.iterations = args.iterations;
  options.seed = args.seed;
  options.configs = args.configs;
  options.strategy = args.strategy;
  options.jobs = args.jobs;
  options.out = args.out;
  run_scene_experiment(parse_scene_set(args.scenes), options);
}

void run_experiment(ExperimentArgs args) {
  if (args.jobs <= 0) args.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (!args.scenes.empty()) return run_on_scenes(args);
  const std::vector<std::string> affordances = split(args.affordances);
  if (affordances.empty()) throw Error("--affordances lists no affordance");
  fs::create_directories(args.out);
  std::ofstream summary(args.out + "/summary.csv");
  if (!summary) throw Error(args.out + "/summary.csv: cannot create");
  summary << summary_header();
  nlohmann::json best_models = nlohmann::json::object();
  std::vector<FigureLayer> layers;
  for (const std::string& name : affordances) {
    ExperimentConfig config = engine::explore::load_experiment(args.configs + "/" + name + ".json");
    config.iterations = args.iterations;
    if (!args.strategy.empty()) {
      config.exploration.strategy = args.strategy == "random" ? engine::explore::Strategy::random
                                                              : engine::explore::Strategy::cmm;
    }
    for (const std::string& required : config.affordance.requires_) {
      if (!best_models.contains(required)) {
        throw Error(name + " requires " + required + ": list " + required + " before " + name +
                    " in --affordances");
      }
      config.requirements[required] = {{"model", best_models[required].get<std::string>()}};
    }
    config.validate();
    const std::string dir = args.out + "/" + name;
    spdlog::info("{}: {} replications of {} iterations on {} threads", name, args.replications,
                 args.iterations, std::min(args.jobs, args.replications));
    const std::vector<ReplicationResult> results = run_replications(config, args, dir);
    std::vector<std::string> dirs;
    for (std::size_t r = 0; r < results.size(); ++r) {
      dirs.push_back(results[r].dir);
      summary << summary_row(name, r + 1, args.seed + static_cast<std::int64_t>(r), results[r]);
      summary.flush();
    }
    const std::size_t best = best_replication(results);
    plot_curves(dir + "/curves.png", dirs);
    fs::copy_file(results[best].dir + "/run.json", dir + "/best.json", fs::copy_options::overwrite_existing);
    best_models[name] = fs::absolute(dir + "/best.json").string();
    layers.push_back({name, dir + "/best.json"});
    spdlog::info("{}: best replication {} (late balanced accuracy {:.3f})", name, best + 1,
                 late_accuracy(results[best].balanced_accuracy));
  }
  write_affordances_figure(args.out, args.configs + "/" + affordances.front() + ".json", layers,
                           static_cast<std::uint64_t>(args.seed));
  spdlog::info("experiment finished: {}/summary.csv, {}/affordances.png", args.out, args.out);
}

}  // namespace

void add_experiment_command(CLI::App& app) {
  auto args = std::make_shared<ExperimentArgs>();
  CLI::App* cmd = app.add_subcommand(
      "experiment",
      "The seed paper's protocol: replications of each affordance (in parallel), lift after "
      "push with push's best model; curves, summary.csv and the affordances map in --out. With --scenes, "
      "the same on every scene (scenes x affordances x replications in parallel, each scene's lift after "
      "its push), pooled over the scenes");
  cmd->add_option("--affordances", args->affordances, "comma-separated, in order")->capture_default_str();
  cmd->add_option("--replications", args->replications, "per affordance")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--iterations", args->iterations, "per replication")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "replication r uses seed + r")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--robot", args->robot, "sim, or replay:DIR")->capture_default_str();
  cmd->add_option("--configs", args->configs, "folder of the presets NAME.json")
      ->check(CLI::ExistingDirectory)
      ->capture_default_str();
  cmd->add_option("--strategy", args->strategy, "cmm (default: the presets') or random (the baseline)")
      ->check(CLI::IsMember({"cmm", "random"}));
  cmd->add_option("--jobs", args->jobs, "runs at once (default: the cores)");
  cmd->add_option("--scenes", args->scenes,
                  "run on many scenes: FAMILY:FROM-TO (generated, e.g. eval:1000-1019; see affmap sim generate "
                  "--help for the families) or a folder of scene files; per-scene outputs in OUT/scenes/<scene>, "
                  "pooled.csv and pooled_summary.csv at the top");
  cmd->add_option("--out", args->out, "output folder")->required();
  cmd->callback([args] { run_experiment(*args); });
}

}  // namespace affmap::server::cli
