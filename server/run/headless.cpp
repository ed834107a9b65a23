#include "server/run/headless.h"

#include <spdlog/spdlog.h>

#include "engine/core/error.h"
#include "server/cli/progress.h"
#include "server/run/csv_outputs.h"
#include "server/run/holdout_evaluation.h"
#include "server/run/run_builder.h"
#include "server/run/run_files.h"

namespace affmap::server {
namespace {

/// Keeps the balanced accuracy of every iteration for the summary.
class AccuracyLog final : public RunListener {
 public:
  std::vector<std::optional<double>> values;
  void on_iteration(const IterationReport& r, const engine::explore::Explorer&) override {
    values.push_back(r.quality ? r.quality->balanced_accuracy : std::nullopt);
  }
};

}  // namespace

ReplicationResult run_to_folder(const engine::explore::ExperimentConfig& config,
                                const RobotChoice& robot, const std::string& config_dir,
                                const std::string& dir, const HeadlessOptions& options) {
  BuiltRun built = build_run(config, robot, load_requirements(config, config_dir));
  Run& run = *built.run;
  CsvOutputs csv(dir);
  cli::Progress progress(config.name + " seed " + std::to_string(config.seed), config.iterations,
                         10, options.plain_progress);
  AccuracyLog accuracy;
  std::unique_ptr<HoldoutEvaluation> holdout;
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
  result.iterations = run.explorer().iteration();
  result.balanced_accuracy = std::move(accuracy.values);
  if (holdout) result.holdout_balanced_accuracy = holdout->last().balanced_accuracy;
  write_run_json(dir, run_record(config, built.description, result.status, result.error, run));
  if (result.status == "finished") write_maps(dir, run);
  if (options.plots) plot_curves(dir + "/metrics.png", {dir});
  return result;
}

}  // namespace affmap::server
