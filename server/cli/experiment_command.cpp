#include "server/cli/experiment_command.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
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
#include "server/run/sweep.h"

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
  std::int64_t metrics_every = 0;
  std::string scenes;
  // Sweeps (server/run/sweep.h).
  std::string executor = "local";
  std::string work;
  SlurmOptions slurm;
  bool dry_run = false;
  std::string collect, progress, task, stage, db;
  int index = -1;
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
SceneExperimentOptions scene_options(const ExperimentArgs& args);

void run_on_scenes(const ExperimentArgs& args) {
  if (args.robot != "sim") throw Error("--scenes runs on the simulator: leave --robot out (or give sim)");
  run_scene_experiment(parse_scene_set(args.scenes), scene_options(args));
}

SceneExperimentOptions scene_options(const ExperimentArgs& args) {
  SceneExperimentOptions options;
  options.affordances = split(args.affordances);
  options.replications = args.replications;
  options.iterations = args.iterations;
  options.seed = args.seed;
  options.configs = args.configs;
  options.strategy = args.strategy;
  options.metrics_every = args.metrics_every;
  options.jobs = args.jobs;
  options.out = args.out;
  return options;
}

// --executor slurm: plan the sweep in --work and submit it.
void plan_and_submit(const ExperimentArgs& args) {
  if (args.scenes.empty()) throw Error("--executor slurm runs a sweep over scenes: give --scenes FAMILY:FROM-TO or a folder");
  if (args.robot != "sim") throw Error("--executor slurm runs on the simulator: leave --robot out (or give sim)");
  if (args.work.empty()) throw Error("--executor slurm needs --work DIR, a folder every node reads and writes");
  if (!args.out.empty()) throw Error("--executor slurm writes into --work DIR; --out is for a local experiment");
  // The tasks run this very program: on a cluster it sits on a file
  // system the nodes share, like --work.
  std::error_code ec;
  const std::string binary = fs::read_symlink("/proc/self/exe", ec).string();
  if (ec) throw Error("cannot tell where this affmap is (/proc/self/exe): " + ec.message());
  plan_sweep(args.scenes, parse_scene_set(args.scenes), scene_options(args), args.slurm, binary, args.work);
  submit_sweep(args.work, args.dry_run, std::cout);
}

void run_experiment(ExperimentArgs args) {
  if (args.jobs <= 0) args.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int modes = !args.collect.empty() + !args.progress.empty() + !args.task.empty();
  if (modes > 1) throw Error("--collect, --progress and --task are one each: give one of them");
  if (!args.task.empty()) {
    if (args.stage.empty() || args.index < 0) throw Error("--task WORK needs --stage AFFORDANCE and --index N");
    const int status = run_sweep_task(args.task, args.stage, args.index);
    if (status != 0) std::exit(status);
    return;
  }
  if (!args.progress.empty()) return print_sweep_progress(args.progress, std::cout);
  if (!args.db.empty() && args.collect.empty()) throw Error("--db goes with --collect (the store to import the sweep's runs into)");
  if (!args.collect.empty()) return collect_sweep(args.collect, args.jobs, args.db);
  if (args.executor == "slurm") return plan_and_submit(args);
  if (args.dry_run) throw Error("--dry-run prints a sweep's job scripts: it goes with --executor slurm");
  if (args.out.empty()) throw Error("--out DIR is required (the experiment's output folder)");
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
    if (args.metrics_every > 0) config.metrics_every = args.metrics_every;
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
  cmd->add_option("--metrics-every", args->metrics_every,
                  "take the ground truth and the metrics at every N-th iteration and the last (default: the "
                  "presets' metrics_every, 1); what the runs learn is the same")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--strategy", args->strategy, "cmm (default: the presets') or random (the baseline)")
      ->check(CLI::IsMember({"cmm", "random"}));
  cmd->add_option("--jobs", args->jobs, "runs at once (default: the cores)");
  cmd->add_option("--scenes", args->scenes,
                  "run on many scenes: FAMILY:FROM-TO (generated, e.g. eval:1000-1019; see affmap sim generate "
                  "--help for the families) or a folder of scene files; per-scene outputs in OUT/scenes/<scene>, "
                  "pooled.csv and pooled_summary.csv at the top");
  cmd->add_option("--out", args->out, "output folder (a local experiment)");
  cmd->add_option("--executor", args->executor,
                  "local (runs here) or slurm (plans a sweep in --work and submits it as Slurm job arrays, one "
                  "per affordance; needs --scenes)")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  cmd->add_option("--work", args->work, "slurm: the sweep's folder, shared by the nodes (must be new or empty)");
  cmd->add_option("--partition", args->slurm.partition, "slurm: sbatch --partition");
  cmd->add_option("--time", args->slurm.time_limit, "slurm: sbatch --time per task, e.g. 1:00:00");
  cmd->add_option("--cpus-per-task", args->slurm.cpus_per_task, "slurm: sbatch --cpus-per-task")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--mem", args->slurm.memory, "slurm: sbatch --mem per task, e.g. 4G");
  cmd->add_option("--sbatch", args->slurm.sbatch_args,
                  "slurm: a further sbatch option for every task, e.g. --sbatch=--requeue (repeatable)");
  cmd->add_option("--scratch", args->slurm.scratch,
                  "slurm: the node-local folder of the tasks' SQLite files (default $SLURM_TMPDIR, $TMPDIR, /tmp)");
  cmd->add_option("--sync-every", args->slurm.sync_every,
                  "slurm: iterations between copies of a running task's store into --work")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_flag("--dry-run", args->dry_run, "slurm: plan the sweep and print its job scripts, submit nothing");
  cmd->add_option("--progress", args->progress, "a sweep's state: every task's, from Slurm's queue and its store");
  cmd->add_option("--collect", args->collect,
                  "build a sweep's outputs in its folder (those of a local experiment, bit for bit), running "
                  "here first what did not finish, resumed from its store");
  cmd->add_option("--db", args->db, "with --collect: import every task's run into this store (the lab's)");
  cmd->add_option("--task", args->task, "what a sweep's job script runs: the sweep's folder (with --stage, --index)");
  cmd->add_option("--stage", args->stage, "with --task: the stage (affordance)");
  cmd->add_option("--index", args->index, "with --task: the element of the stage's array ($SLURM_ARRAY_TASK_ID)");
  cmd->callback([args] { run_experiment(*args); });
}

}  // namespace affmap::server::cli
