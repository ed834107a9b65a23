#include "server/run/replication_figures.h"

#include <algorithm>
#include <cstdio>

namespace affmap::server {
namespace {

std::optional<double> at(const AccuracyCurve& curve, std::size_t iteration) {
  if (iteration == 0 || iteration > curve.size()) return std::nullopt;
  return curve[iteration - 1];
}

/// Mean of the defined values of iterations [first, last] (1-based, inclusive).
std::optional<double> mean(const AccuracyCurve& curve, std::size_t first, std::size_t last) {
  double sum = 0.0;
  int count = 0;
  for (std::size_t i = first; i <= std::min(last, curve.size()); ++i) {
    if (curve[i - 1]) sum += *curve[i - 1], ++count;
  }
  if (count == 0) return std::nullopt;
  return sum / count;
}

}  // namespace

double late_accuracy(const AccuracyCurve& curve) {
  const std::size_t n = curve.size();
  if (n == 0) return -1.0;
  return mean(curve, n - std::max<std::size_t>(1, n / 10) + 1, n).value_or(-1.0);
}

std::size_t best_replication(const std::vector<ReplicationResult>& results) {
  std::size_t best = 0;
  for (std::size_t r = 1; r < results.size(); ++r) {
    if (late_accuracy(results[r].balanced_accuracy) > late_accuracy(results[best].balanced_accuracy)) best = r;
  }
  return best;
}

std::string format_figure(std::optional<double> v) {
  if (!v) return "";
  char text[32];
  std::snprintf(text, sizeof text, "%.4f", *v);
  return text;
}

std::string summary_header() {
  return "affordance,replication,seed,status,iterations,balanced_accuracy_final,"
         "balanced_accuracy_at_half,min_balanced_accuracy_after_half,late_mean\n";
}

std::string summary_row(const std::string& affordance, std::size_t replication, std::int64_t seed,
                        const ReplicationResult& res) {
  const AccuracyCurve& ba = res.balanced_accuracy;
  const std::size_t half = ba.size() / 2;
  std::optional<double> min_after;
  for (std::size_t i = half; i < ba.size(); ++i) {
    if (ba[i] && (!min_after || *ba[i] < *min_after)) min_after = ba[i];
  }
  return affordance + ',' + std::to_string(replication) + ',' + std::to_string(seed) + ',' + res.status + ',' +
         std::to_string(res.iterations) + ',' + format_figure(ba.empty() ? std::nullopt : ba.back()) + ',' +
         format_figure(half < ba.size() ? ba[half] : std::nullopt) + ',' + format_figure(min_after) + ',' +
         format_figure(late_accuracy(ba)) + '\n';
}

RunFigures run_figures(const AccuracyCurve& curve) {
  RunFigures f;
  f.at_50 = at(curve, 50);
  f.at_100 = at(curve, 100);
  f.at_150 = at(curve, 150);
  f.at_300 = at(curve, std::min<std::size_t>(300, curve.size()));
  for (std::size_t i = 151; i <= curve.size(); ++i) {
    const std::optional<double>& v = curve[i - 1];
    if (v && (!f.lowest_after_150 || *v < *f.lowest_after_150)) f.lowest_after_150 = v;
  }
  f.mean_1_150 = mean(curve, 1, 150);
  f.mean_1_300 = mean(curve, 1, 300);
  return f;
}

ObjectSpread object_spread(const std::vector<std::string>& target_objects, const std::vector<std::string>& movable,
                           std::size_t first) {
  ObjectSpread out;
  std::vector<std::size_t> count(movable.size(), 0);
  std::size_t executed = 0;
  for (std::size_t i = 0; i < std::min(first, target_objects.size()); ++i) {
    if (target_objects[i].empty()) continue;
    ++executed;
    const auto at = std::find(movable.begin(), movable.end(), target_objects[i]);
    if (at != movable.end()) ++count[static_cast<std::size_t>(at - movable.begin())];
  }
  if (movable.empty() || executed == 0) return out;
  out.untried = static_cast<double>(std::count(count.begin(), count.end(), std::size_t{0}));
  out.top_share = static_cast<double>(*std::max_element(count.begin(), count.end())) / static_cast<double>(executed);
  return out;
}

std::vector<std::optional<double>> as_row(const RunFigures& f) {
  return {f.at_50, f.at_100, f.at_150, f.at_300, f.lowest_after_150, f.mean_1_150, f.mean_1_300};
}

std::vector<std::string> figure_columns() {
  return {"ba_50", "ba_100", "ba_150", "ba_300", "lowest_after_150", "mean_1_150", "mean_1_300"};
}

}  // namespace affmap::server
