#pragma once
/// @file
/// Makes every completed iteration durable in the store before the next
/// action starts: the sample, the metrics, the run-side state (exploration
/// generator, counters, robot state), the scene and, as the store decides, a
/// classifier snapshot — in one transaction.

#include <nlohmann/json.hpp>

#include "db/store.h"
#include "robot/robot.h"
#include "server/run/run.h"

namespace affmap::server {

class StoreListener final : public RunListener {
 public:
  /// @param store the run's writer connection (not owned; outlives this)
  /// @param robot the run's robot, for its state (not owned; outlives this)
  StoreListener(db::Store& store, db::RunId run, const robot::Robot& robot);

  /// @throw db::StoreError when the commit fails (disk full, locked...): the
  ///        iteration is then not acknowledged and the run must stop
  void on_iteration(const IterationReport& report, const engine::explore::Explorer& explorer) override;

  /// What the store keeps as run-side state, and what resume gives back to
  /// the explorer and the robot.
  static nlohmann::json run_state(const engine::explore::Explorer& explorer, const robot::Robot& robot);

 private:
  db::Store& store_;
  db::RunId run_;
  const robot::Robot& robot_;
};

/// The metrics of an iteration as the store keeps them (also the names the
/// API and dashboard use): precision, recall, balanced_accuracy,
/// samples_effect, samples_no_effect, components_effect, components_no_effect,
/// segments, unreachable, and the stage times describe_ms, score_ms,
/// choose_ms, detect_ms, learn_ms, observe_ms, execute_ms.
std::vector<db::Metric> iteration_metrics(const IterationReport& report, std::size_t segments);

}  // namespace affmap::server
