#include "server/run/pooled_results.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include <spdlog/spdlog.h>

#include "engine/core/error.h"

namespace affmap::server {
namespace {

/// Running means of each figure, defined values only.
struct FigureMeans {
  std::vector<double> sum = std::vector<double>(7, 0.0);
  std::vector<int> count = std::vector<int>(7, 0);
  void add(const RunFigures& f) {
    const std::vector<std::optional<double>> row = as_row(f);
    for (std::size_t k = 0; k < row.size(); ++k) {
      if (row[k]) sum[k] += *row[k], ++count[k];
    }
  }
  RunFigures means() const {
    std::vector<std::optional<double>> m(sum.size());
    for (std::size_t k = 0; k < sum.size(); ++k) {
      if (count[k] > 0) m[k] = sum[k] / count[k];
    }
    return {m[0], m[1], m[2], m[3], m[4], m[5], m[6]};
  }
};

bool finished(const PooledRun& r) { return r.status == "finished"; }

std::string figures(const RunFigures& f) {
  std::string out;
  for (const std::optional<double>& v : as_row(f)) out += ',' + format_figure(v);
  return out;
}

std::string spread_cells(const ObjectSpread& s) { return ',' + format_figure(s.untried) + ',' + format_figure(s.top_share); }

/// Means of the defined spreads.
struct SpreadMeans {
  double untried = 0, top = 0;
  int n_untried = 0, n_top = 0;
  std::optional<double> max_top;
  void add(const ObjectSpread& s) {
    if (s.untried) untried += *s.untried, ++n_untried;
    if (s.top_share) {
      top += *s.top_share, ++n_top;
      if (!max_top || *s.top_share > *max_top) max_top = s.top_share;
    }
  }
  ObjectSpread means() const {
    ObjectSpread m;
    if (n_untried > 0) m.untried = untried / n_untried;
    if (n_top > 0) m.top_share = top / n_top;
    return m;
  }
};

/// Writes `text` to path via a temporary file renamed over it.
void write_whole(const std::string& path, const std::string& text) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!(out << text) || !out.flush()) throw Error(temporary + ": cannot write");
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) throw Error(path + ": cannot write: " + ec.message());
}

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// Scenes of `affordance` in the order the runs name them.
std::vector<std::string> scenes_of(const std::vector<PooledRun>& runs, const std::string& affordance) {
  std::vector<std::string> out;
  for (const PooledRun& r : runs) {
    if (r.affordance == affordance && std::find(out.begin(), out.end(), r.scene) == out.end()) out.push_back(r.scene);
  }
  return out;
}

/// Mean of the finished runs' curves that `take` selects, per iteration.
template <typename Take>
AccuracyCurve mean_curve(const std::vector<PooledRun>& runs, Take take) {
  std::vector<double> sum;
  std::vector<int> count;
  for (const PooledRun& r : runs) {
    if (!finished(r) || !take(r)) continue;
    if (r.curve.size() > sum.size()) sum.resize(r.curve.size(), 0.0), count.resize(r.curve.size(), 0);
    for (std::size_t i = 0; i < r.curve.size(); ++i) {
      if (r.curve[i]) sum[i] += *r.curve[i], ++count[i];
    }
  }
  AccuracyCurve out(sum.size());
  for (std::size_t i = 0; i < sum.size(); ++i) {
    if (count[i] > 0) out[i] = sum[i] / count[i];
  }
  return out;
}

}  // namespace

std::vector<PooledSummary> pool(const std::vector<PooledRun>& runs) {
  std::vector<std::string> affordances;
  for (const PooledRun& r : runs) {
    if (std::find(affordances.begin(), affordances.end(), r.affordance) == affordances.end()) {
      affordances.push_back(r.affordance);
    }
  }
  std::vector<PooledSummary> out;
  for (const std::string& a : affordances) {
    PooledSummary s;
    s.affordance = a;
    FigureMeans all;
    SpreadMeans all_spread;
    double agreement = 0;
    int agreements = 0;
    std::optional<double> worst;
    for (const std::string& scene : scenes_of(runs, a)) {
      FigureMeans mine;
      std::size_t n = 0;
      for (const PooledRun& r : runs) {
        if (r.affordance != a || r.scene != scene || !finished(r)) continue;
        const RunFigures f = run_figures(r.curve);
        all.add(f);
        all_spread.add(r.spread);
        if (r.label_agreement) agreement += *r.label_agreement, ++agreements;
        mine.add(f);
        ++n;
      }
      if (n == 0) continue;
      ++s.scenes;
      s.runs += n;
      const RunFigures m = mine.means();
      if (m.mean_1_300 && (!worst || *m.mean_1_300 < *worst)) {
        worst = m.mean_1_300;
        s.worst_scene = scene;
        s.worst_runs = n;
        s.worst = m;
      }
    }
    s.mean = all.means();
    s.spread = all_spread.means();
    s.max_top_share = all_spread.max_top;
    if (agreements > 0) s.label_agreement = agreement / agreements;
    out.push_back(std::move(s));
  }
  return out;
}

PooledCurves pool_curves(const std::vector<PooledRun>& runs, const std::string& affordance,
                         const std::string& worst_scene) {
  PooledCurves out;
  out.mean = mean_curve(runs, [&](const PooledRun& r) { return r.affordance == affordance; });
  out.worst = mean_curve(runs, [&](const PooledRun& r) { return r.affordance == affordance && r.scene == worst_scene; });
  out.low.assign(out.mean.size(), std::nullopt);
  out.high.assign(out.mean.size(), std::nullopt);
  for (const std::string& scene : scenes_of(runs, affordance)) {
    const AccuracyCurve c =
        mean_curve(runs, [&](const PooledRun& r) { return r.affordance == affordance && r.scene == scene; });
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!c[i]) continue;
      if (!out.low[i] || *c[i] < *out.low[i]) out.low[i] = c[i];
      if (!out.high[i] || *c[i] > *out.high[i]) out.high[i] = c[i];
    }
  }
  return out;
}

void write_pooled_runs(const std::string& path, const std::vector<PooledRun>& runs) {
  std::string text = "scene,affordance,replication,seed,status,iterations";
  for (const std::string& c : figure_columns()) text += ',' + c;
  text += ",objects_untried_150,top_object_share_150,label_truth_agreement\n";
  for (const PooledRun& r : runs) {
    text += r.scene + ',' + r.affordance + ',' + std::to_string(r.replication) + ',' + std::to_string(r.seed) + ',' +
            r.status + ',' + std::to_string(r.iterations) + figures(run_figures(r.curve)) + spread_cells(r.spread) +
            ',' + format_figure(r.label_agreement) + '\n';
  }
  write_whole(path, text);
}

void write_pooled_summary(const std::string& path, const std::vector<PooledSummary>& summaries) {
  std::string text = "affordance,statistic,scene,scenes,runs";
  for (const std::string& c : figure_columns()) text += ',' + c;
  text += ",objects_untried_150,top_object_share_150,max_top_object_share_150,label_truth_agreement\n";
  for (const PooledSummary& s : summaries) {
    text += s.affordance + ",mean,," + std::to_string(s.scenes) + ',' + std::to_string(s.runs) + figures(s.mean) +
            spread_cells(s.spread) + ',' + format_figure(s.max_top_share) + ',' + format_figure(s.label_agreement) +
            '\n';
    if (!s.worst_scene.empty()) {
      text += s.affordance + ",worst_scene," + s.worst_scene + ",1," + std::to_string(s.worst_runs) +
              figures(s.worst) + ",,,,\n";
    }
  }
  write_whole(path, text);
}

void write_pooled_curves(const std::string& path, const PooledCurves& c) {
  std::string text = "iteration,mean,low,high,worst\n";
  const auto value = [](const AccuracyCurve& curve, std::size_t i) {
    return format_figure(i < curve.size() ? curve[i] : std::nullopt);
  };
  for (std::size_t i = 0; i < c.mean.size(); ++i) {
    text += std::to_string(i + 1) + ',' + value(c.mean, i) + ',' + value(c.low, i) + ',' + value(c.high, i) + ',' +
            value(c.worst, i) + '\n';
  }
  write_whole(path, text);
}

bool plot_pooled(const std::string& png, const std::string& curves_csv, const std::string& title,
                 const std::string& worst_scene) {
  const std::string script = std::string(AFFMAP_SOURCE_DIR) + "/scripts/plot_pooled.py";
  const std::string command = "/usr/bin/python3 " + quoted(script) + " " + quoted(png) + " " + quoted(curves_csv) +
                              " " + quoted(title) + " " + quoted(worst_scene) + " 2>&1";
  const int status = std::system(command.c_str());
  if (status != 0) {
    spdlog::warn("plotting {} failed (exit {}): is python3-matplotlib installed?", png, status);
    return false;
  }
  return true;
}

}  // namespace affmap::server
