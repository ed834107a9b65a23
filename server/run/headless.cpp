#include "server/run/headless.h"

#include <filesystem>

#include <spdlog/spdlog.h>

#include "db/store.h"
#include "engine/core/error.h"
#include "server/run/csv_outputs.h"
#include "server/run/holdout_evaluation.h"
#include "server/run/open_run.h"
#include "server/run/progress.h"
#include "server/run/run_export.h"
#include "server/run/run_files.h"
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

// Runs `opened` up to its config's iterations, recording into files and
// the store.
ReplicationResult drive(OpenedRun& opened, const std::string& dir, const HeadlessOptions& options,
                        db::Store* store, bool append) {
  const ExperimentConfig& config = opened.config();
  Run& run = opened.run();
  CsvOutputs csv(dir, append);
  Progress progress(config.name + " seed " + std::to_string(config.seed), config.iterations, 10,
                    options.plain_progress);
  AccuracyLog accuracy;
  std::vector<std::unique_ptr<RunListener>> callers;
  for (const ListenerFactory& make : options.listeners) callers.push_back(make(opened));
  std::vector<RunListener*> listeners;
  for (const auto& l : callers) listeners.push_back(l.get());
  std::unique_ptr<HoldoutEvaluation> holdout;
  std::vector<HeldOutScene> held_out = opened.take_held_out();
  if (!held_out.empty()) {
    holdout = std::make_unique<HoldoutEvaluation>(std::move(held_out), dir);
    listeners.push_back(holdout.get());
  }
  listeners.insert(listeners.end(), {&csv, &progress, &accuracy});
  opened.listen(store, listeners);
  ReplicationResult result;
  result.dir = dir;
  result.status = "finished";
  result.run_id = opened.id();
  try {
    while (run.explorer().iteration() < config.iterations) {
      if (options.stop_requested && options.stop_requested()) {
        result.status = "stopped";
        result.error = "stopped at iteration " + std::to_string(run.explorer().iteration()) + " of " +
                       std::to_string(config.iterations) + " (asked to stop)";
        spdlog::warn("{} seed {}: {}", config.name, config.seed, result.error);
        break;
      }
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
      const db::RunStatus status = result.status == "finished"  ? db::RunStatus::finished
                                   : result.status == "stopped" ? db::RunStatus::stopped
                                                                : db::RunStatus::failed;
      store->set_status(*opened.id(), status, "cli", result.error);
    } catch (const Error& e) {
      spdlog::error("run {}: could not record its end in the store: {}", *opened.id(), e.what());
    }
  }
  result.iterations = run.explorer().iteration();
  result.balanced_accuracy = std::move(accuracy.values);
  result.target_objects = std::move(accuracy.objects);
  result.labels_with_truth = accuracy.with_truth;
  result.labels_agreeing = accuracy.agreeing;
  if (holdout) result.holdout_balanced_accuracy = holdout->last().balanced_accuracy;
  nlohmann::json record = run_record(config, opened.description(), result.status, result.error, run);
  if (opened.id()) record["run_id"] = *opened.id();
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
  std::unique_ptr<db::Store> store;
  if (!options.db_path.empty()) store = db::Store::open(options.db_path);
  NewRunRecord record;
  record.name = config.name;
  record.tags = options.tags;
  record.code_version = std::string(kVersion) + " (" + kRevision + ")";
  record.files = std::filesystem::absolute(dir).lexically_normal().string();
  OpenedRun opened = open_new_run(config, robot, std::move(requirements), store.get(), record, "cli");
  if (store) spdlog::info("{}: run {} in {}", config.name, *opened.id(), options.db_path);
  return drive(opened, dir, options, store.get(), false);
}

ReplicationResult resume_run(const std::string& db_path, db::RunId id, std::int64_t iterations,
                             const std::string& dir, const HeadlessOptions& options) {
  std::unique_ptr<db::Store> store = db::Store::open(db_path);
  StoredRunOpening how;
  how.begin_as = "cli";
  how.iterations = iterations;
  OpenedRun opened = open_stored_run(*store, id, how);
  // Without a folder: the one the run was started with, else run-ID here.
  std::string files = dir;
  if (files.empty()) {
    const nlohmann::json& stored = opened.stored_config();
    files = stored.is_object() && stored.contains("files") && stored["files"].is_string()
                ? stored["files"].get<std::string>()
                : std::filesystem::absolute("run-" + std::to_string(id)).lexically_normal().string();
  }
  spdlog::info("{}: resuming run {} at iteration {} of {}; files in {}", opened.config().name, id,
               opened.next_iteration(), opened.config().iterations, files);
  return drive(opened, files, options, store.get(), true);
}

ReplicationResult stored_result(db::Store& store, db::RunId id, const std::string& dir) {
  const db::RunInfo info = store.run(id);
  ReplicationResult result;
  result.dir = dir;
  result.status = std::string(db::to_string(info.status));
  result.error = info.status == db::RunStatus::failed ? info.status_reason : "";
  result.iterations = info.iteration_count;
  result.run_id = id;
  const std::size_t n = static_cast<std::size_t>(std::max<std::int64_t>(0, info.iteration_count));
  result.balanced_accuracy.assign(n, std::nullopt);
  for (const db::StoredMetric& m : store.metrics(id)) {
    if (m.metric.name == "balanced_accuracy" && m.iteration >= 1 && static_cast<std::size_t>(m.iteration) <= n) {
      result.balanced_accuracy[static_cast<std::size_t>(m.iteration - 1)] = m.metric.value;
    }
  }
  result.target_objects.assign(n, "");
  for (const SampleRow& row : stored_sample_rows(store, id)) {
    if (row.iteration < 1 || static_cast<std::size_t>(row.iteration) > n) continue;
    if (row.outcome.status == core::OutcomeStatus::executed) {
      result.target_objects[static_cast<std::size_t>(row.iteration - 1)] = row.target_object;
    }
    if (row.sample && row.truth) {
      ++result.labels_with_truth;
      result.labels_agreeing += (row.sample->label == core::Label::effect) == *row.truth;
    }
  }
  return result;
}

}  // namespace affmap::server
