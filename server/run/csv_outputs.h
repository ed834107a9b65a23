#pragma once
/// @file
/// A run's files: metrics.csv (one row per iteration) and samples.csv (one
/// row per interaction), written and flushed as iterations complete.

#include <cstddef>
#include <fstream>
#include <optional>
#include <string>

#include "server/run/run.h"

namespace affmap::server {

/// metrics.csv columns:
///   iteration, precision, recall, balanced_accuracy (empty when undefined),
///   samples_effect, samples_no_effect, components_effect, components_no_effect,
///   segments, describe_ms, score_ms, choose_ms, detect_ms, learn_ms,
///   observe_ms, execute_ms, truth_ms (the metrics' own cost: the ground
///   truth of the scene observed; files written before it have no such
///   column, and a run resumed into them keeps their layout)
/// samples.csv: the layout of server/run/sample_rows.h, one row per
/// interaction (the target's truth is for checking the detector against
/// it; the learner never sees it).
class CsvOutputs final : public RunListener {
 public:
  /// Creates (truncates) both files in `directory`, writing their headers;
  /// with `append`, adds to existing files instead (a resumed run).
  /// @throw affmap::Error when a file cannot be created
  explicit CsvOutputs(const std::string& directory, bool append = false);

  void on_iteration(const IterationReport& report, const engine::explore::Explorer& explorer) override;

 private:
  std::ofstream metrics_;
  std::ofstream samples_;
  /// The f columns of samples.csv, once its header is written.
  std::optional<std::size_t> samples_dimension_;
  /// Whether metrics.csv has the truth_ms column (a run resumed into files
  /// written before it existed keeps their layout).
  bool metrics_truth_ms_ = true;
};

}  // namespace affmap::server
