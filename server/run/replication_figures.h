#pragma once
/// @file
/// The figures `affmap experiment` reports of one replication: from its
/// balanced accuracy per iteration (the seed paper's measure, in-sample),
/// today's summary.csv row and the pooled figures of a scene family.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "server/run/headless.h"

namespace affmap::server {

/// Balanced accuracy per iteration; element i is iteration i + 1 (nullopt
/// where undefined: no positive or no negative in the truth).
using AccuracyCurve = std::vector<std::optional<double>>;

/// Mean of the defined values over the last tenth of a run (-1 when none):
/// what picks the best replication.
double late_accuracy(const AccuracyCurve& curve);

/// The replication with the best late accuracy (the first of equals).
std::size_t best_replication(const std::vector<ReplicationResult>& results);

/// summary.csv (one scene): header, and one row per replication.
std::string summary_header();
std::string summary_row(const std::string& affordance, std::size_t replication, std::int64_t seed,
                        const ReplicationResult& result);

/// The pooled CSV's figures of one run. At 50, 100, 150: nullopt when the
/// run is shorter; at_300: at 300, or at the last iteration of a shorter
/// run; lowest_after_150: over iterations 151 on (nullopt when there are
/// none); mean_1_150 and mean_1_300: over iterations 1 to 150 (or 300, or
/// the last), defined values only.
struct RunFigures {
  std::optional<double> at_50, at_100, at_150, at_300, lowest_after_150, mean_1_150, mean_1_300;
};
RunFigures run_figures(const AccuracyCurve& curve);

/// How the first `first` interactions spread over a scene's movable
/// objects: how many of them were never acted on, and the share of the
/// executed actions that went to the one acted on most. nullopt without
/// movable objects or without an executed action among the first.
struct ObjectSpread {
  std::optional<double> untried, top_share;
};
ObjectSpread object_spread(const std::vector<std::string>& target_objects, const std::vector<std::string>& movable,
                           std::size_t first = 150);

/// The figures in the pooled CSV's column order, and the column names.
std::vector<std::optional<double>> as_row(const RunFigures& f);
std::vector<std::string> figure_columns();

/// "%.4f", or empty for nullopt.
std::string format_figure(std::optional<double> v);

}  // namespace affmap::server
