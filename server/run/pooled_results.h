#pragma once
/// @file
/// An experiment over a family of scenes, pooled: one row per (scene,
/// affordance, replication), per affordance the mean over scenes ×
/// replications and the worst scene, and the curves behind them.

#include <cstdint>
#include <string>
#include <vector>

#include "server/run/replication_figures.h"

namespace affmap::server {

struct PooledRun {
  std::string scene, affordance;
  std::size_t replication = 1;  ///< from 1
  std::int64_t seed = 0;
  std::string status;           ///< "finished", "failed", or why it never ran
  std::int64_t iterations = 0;
  AccuracyCurve curve;
  /// Over its first 150 interactions (replication_figures.h).
  ObjectSpread spread;
  /// The fraction of its labels that agree with the target's ground truth
  /// (nullopt without both).
  std::optional<double> label_agreement;
};

struct PooledSummary {
  std::string affordance;
  /// Scenes and finished runs pooled.
  std::size_t scenes = 0, runs = 0;
  /// Each figure's mean over the finished runs where it is defined.
  RunFigures mean;
  /// The scene whose mean over 1–300 (mean_1_300), averaged over its
  /// finished replications, is the lowest; its figures so averaged.
  std::string worst_scene;
  std::size_t worst_runs = 0;
  RunFigures worst;
  /// Means of the runs' object spread, and the largest top share of any run.
  ObjectSpread spread;
  std::optional<double> max_top_share;
  /// Mean of the runs' label agreement.
  std::optional<double> label_agreement;
};

/// One summary per affordance, in the order the runs first name them.
std::vector<PooledSummary> pool(const std::vector<PooledRun>& runs);

/// Per iteration (element i: iteration i + 1): the mean over the finished
/// runs of `affordance`, the lowest and highest of its scenes' curves (each
/// the mean over that scene's replications) and the curve of `worst_scene`.
struct PooledCurves {
  AccuracyCurve mean, low, high, worst;
};
PooledCurves pool_curves(const std::vector<PooledRun>& runs, const std::string& affordance,
                         const std::string& worst_scene);

/// The files, each written whole to a temporary file and renamed over the
/// last: pooled.csv (scene, affordance, replication, seed, status,
/// iterations, then figure_columns(), objects_untried_150,
/// top_object_share_150, label_truth_agreement), pooled_summary.csv (affordance, statistic "mean"
/// or "worst_scene", scene, scenes, runs, then the figures and the spread;
/// the mean row's max_top_object_share_150 is the largest of any run) and
/// a curves CSV (iteration, mean, low, high, worst).
/// @throw affmap::Error when a file cannot be written
void write_pooled_runs(const std::string& path, const std::vector<PooledRun>& runs);
void write_pooled_summary(const std::string& path, const std::vector<PooledSummary>& summaries);
void write_pooled_curves(const std::string& path, const PooledCurves& curves);

/// The mean curve with the band of the scenes' curves and the worst
/// scene's (scripts/plot_pooled.py, matplotlib).
/// @return false (with a warning logged) when the plotting tool is missing or fails
bool plot_pooled(const std::string& png, const std::string& curves_csv, const std::string& title,
                 const std::string& worst_scene);

}  // namespace affmap::server
