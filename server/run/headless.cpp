#include "server/run/headless.h"

#include <filesystem>

#include <spdlog/spdlog.h>

#include "db/store.h"
#include "engine/core/error.h"
#include "server/cli/progress.h"
#include "server/run/csv_outputs.h"
#include "server/run/holdout_evaluation.h"
#include "server/run/run_builder.h"
#include "server/run/run_files.h"
#include "server/run/store_listener.h"
#include "server/live/rviz_maps.h"
#include "server/version.h"

namespace affmap::server {
namespace {

using engine::explore::ExperimentConfig;

/// Keeps the balanced accuracy of every iteration for the summary.
class AccuracyLog final : public RunListener {
 public:
  std::vector<std::optional<double>> values;
  std::vector<std::string> objects;
  std::int64_t with_truth = 0, agreeing = 0;
  void on_iteration(const IterationReport& r, const engine::explore::Explorer&) override {
    values.push_back(r.quality ? r.quality->balanced_accuracy : std::nullopt);
    objects.push_back(r.interaction.outcome.status == core::OutcomeStatus::executed ? r.target_object : "");
    if (r.interaction.sample && r.target_truth) {
      ++with_truth;
      agreeing += (r.interaction.sample->label == core::Label::effect) == *r.target_truth;
    }
  }
};

/// Maps for RViz while a run drives the robot over ROS (none otherwise, or
/// with a warning when the master cannot take them).
std::unique_ptr<RunListener> rviz_maps(const RobotChoice& robot, std::int64_t id,
                                       const std::vector<engine::explore::Requirement>& requirements) {
  if (robot.kind != RobotChoice::Kind::ros) return nullptr;
  try {
    return std::make_unique<live::RvizMaps>(id, requirements);
  } catch (const Error& e) {
    spdlog::warn("no maps for RViz: {}", e.what());
    return nullptr;
  }
}

struct Store {
  std::unique_ptr<db::Store> store;
  db::RunId id = 0;
};

// Runs `built` up to config.iterations, recording into files and the store.
ReplicationResult drive(const ExperimentConfig& config, BuiltRun& built, const std::string& dir,
                        const HeadlessOptions& options, Store* store, bool append,
                        std::unique_ptr<RunListener> rviz) {
  Run& run = *built.run;
  CsvOutputs csv(dir, append);
  cli::Progress progress(config.name + " seed " + std::to_string(config.seed), config.iterations,
                         10, options.plain_progress);
  AccuracyLog accuracy;
  std::unique_ptr<HoldoutEvaluation> holdout;
  std::unique_ptr<StoreListener> durable;
  if (store) {
    durable = std::make_unique<StoreListener>(*store->store, store->id, run.robot());
    run.add_listener(durable.get());  // first: nothing is shown before it is durable
  }
  if (rviz) run.add_listener(rviz.get());
  if (!built.held_out.empty()) {
    holdout = std::make_unique<HoldoutEvaluation>(std::move(built.held_out), dir);
    run.add_listener(holdout.get());
  }
  run.add_listener(&csv);
  run.add_listener(&progress);
  run.add_listener(&accuracy);
  ReplicationResult result;
  result.dir = dir;
  result.status = "finished";
  if (store) result.run_id = store->id;
  try {
    while (run.explorer().iteration() < config.iterations) {
      if (!run.step()) {
        throw Error("the run awaits an operator's label, and a headless run has no operator: "
                    "use the operator detector with affmap serve");
      }
    }
  } catch (const Error& e) {
    result.status = "failed";
    result.error = e.what();
    spdlog::error("{} seed {}: {}", config.name, config.seed, e.what());
  }
  if (store) {
    try {
      store->store->set_status(store->id, result.status == "finished" ? db::RunStatus::finished
                                                                       : db::RunStatus::failed,
                               "cli", result.error);
    } catch (const Error& e) {
      spdlog::error("run {}: could not record its end in the store: {}", store->id, e.what());
    }
  }
  result.iterations = run.explorer().iteration();
  result.balanced_accuracy = std::move(accuracy.values);
  result.target_objects = std::move(accuracy.objects);
  result.labels_with_truth = accuracy.with_truth;
  result.labels_agreeing = accuracy.agreeing;
  if (holdout) result.holdout_balanced_accuracy = holdout->last().balanced_accuracy;
  nlohmann::json record = run_record(config, built.description, result.status, result.error, run);
  if (store) record["run_id"] = store->id;
  write_run_json(dir, record);
  if (result.status == "finished") write_maps(dir, run);
  if (options.plots) plot_curves(dir + "/metrics.png", {dir});
  return result;
}

}  // namespace

ReplicationResult run_to_folder(const ExperimentConfig& config, const RobotChoice& robot,
                                const std::string& config_dir, const std::string& dir,
                                const HeadlessOptions& options) {
  std::vector<engine::explore::Requirement> requirements = load_requirements(config, config_dir);
  std::optional<Store> store;
  if (!options.db_path.empty()) {
    store.emplace();
    store->store = db::Store::open(options.db_path);
    db::NewRun run;
    run.name = config.name;
    run.config = stored_run_config(config, robot, requirements);
    run.tags = options.tags;
    run.code_version = std::string(kVersion) + " (" + kRevision + ")";
    store->id = store->store->create_run(run, "cli");
    store->store->begin_run(store->id, "cli");
    spdlog::info("{}: run {} in {}", config.name, store->id, options.db_path);
  }
  std::unique_ptr<RunListener> rviz = rviz_maps(robot, store ? store->id : 0, requirements);
  BuiltRun built = build_run(config, robot, std::move(requirements));
  return drive(config, built, dir, options, store ? &*store : nullptr, false, std::move(rviz));
}

ReplicationResult resume_run(const std::string& db_path, db::RunId id, std::int64_t iterations,
                             const std::string& dir, const HeadlessOptions& options) {
  Store store;
  store.store = db::Store::open(db_path);
  store.id = id;
  const db::RunInfo info = store.store->run(id);
  StoredRunConfig stored = parse_stored_run_config(info.config, id);
  ExperimentConfig& config = stored.config;
  if (iterations > 0) config.iterations = iterations;
  const RobotChoice& robot = stored.robot;
  std::vector<engine::explore::Requirement>& requirements = stored.requirements;
  std::unique_ptr<RunListener> rviz = rviz_maps(robot, id, requirements);
  BuiltRun built = build_run(config, robot, std::move(requirements));
  const db::ResumeState resume = store.store->begin_run(id, "cli");
  if (resume.model) {
    nlohmann::json explorer = resume.state.at("explorer");
    explorer["model"] = resume.model->to_json();
    built.run->explorer().restore(explorer);
    built.run->robot().restore_state(resume.state.at("robot"));
  }
  spdlog::info("{}: resuming run {} at iteration {} of {}", config.name, id, resume.next_iteration,
               config.iterations);
  return drive(config, built, dir, options, &store, true, std::move(rviz));
}

}  // namespace affmap::server
