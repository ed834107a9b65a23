#pragma once
/// @file
/// Quality on scenes the run never acts on: after every iteration, the
/// current model (with its requirements) scores held-out scenes, and the soft
/// metrics are pooled over them into DIR/holdout.csv. Scenes are segmented
/// and described once: they do not change.

#include <fstream>
#include <string>
#include <vector>

#include "engine/explore/explorer.h"
#include "server/run/run.h"

namespace affmap::server {

struct HeldOutScene {
  std::string name;
  engine::explore::Scene scene;
  /// Per-supervoxel truth.
  std::vector<bool> truth;
};

class HoldoutEvaluation final : public RunListener {
 public:
  /// Writes DIR/holdout.csv: iteration, precision, recall, balanced_accuracy.
  /// @throw affmap::Error when the file cannot be created or there is no scene
  HoldoutEvaluation(std::vector<HeldOutScene> scenes, const std::string& dir);

  void on_iteration(const IterationReport& report, const engine::explore::Explorer& explorer) override;

  /// The pooled quality after the last iteration.
  const engine::explore::Quality& last() const { return last_; }

 private:
  std::vector<HeldOutScene> scenes_;
  std::ofstream csv_;
  engine::explore::Quality last_;
};

}  // namespace affmap::server
