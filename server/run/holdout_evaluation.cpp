#include "server/run/holdout_evaluation.h"

#include <cstdio>
#include <filesystem>

#include "engine/core/error.h"

namespace affmap::server {
namespace {

std::string number(const std::optional<double>& v) {
  if (!v) return "";
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", *v);
  return text;
}

}  // namespace

HoldoutEvaluation::HoldoutEvaluation(std::vector<HeldOutScene> scenes, const std::string& dir)
    : scenes_(std::move(scenes)) {
  if (scenes_.empty()) throw Error("a held-out evaluation needs at least one scene");
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/holdout.csv";
  csv_.open(path, std::ios::trunc);
  if (!csv_) throw Error(path + ": cannot create");
  csv_ << "iteration,precision,recall,balanced_accuracy\n";
  csv_.flush();
}

void HoldoutEvaluation::on_iteration(const IterationReport& report,
                                     const engine::explore::Explorer& explorer) {
  // Pooled soft counts over every held-out supervoxel.
  Eigen::VectorXd all_p;
  std::vector<bool> all_truth;
  for (const HeldOutScene& s : scenes_) {
    const Eigen::VectorXd p = explorer.score(s.scene.features);
    const Eigen::Index start = all_p.size();
    all_p.conservativeResize(start + p.size());
    all_p.segment(start, p.size()) = p;
    all_truth.insert(all_truth.end(), s.truth.begin(), s.truth.end());
  }
  last_ = engine::explore::soft_quality(all_p, all_truth);
  csv_ << report.interaction.iteration << ',' << number(last_.precision) << ','
       << number(last_.recall) << ',' << number(last_.balanced_accuracy) << '\n';
  csv_.flush();
}

}  // namespace affmap::server
