// The CMM's two covariance estimators side by side (engine/cmm/options.h):
// the seed paper's Σ = (S + c·I)/n at several c, and the prior estimator
// Σ = (S + ν₀Ψ)/(n + ν₀) in feature and in data density units.
//
// 1. Synthetic 48-d streams: two classes, each a mixture of overlapping
//    anisotropic Gaussian blobs (tests/engine/cmm/synthetic.h), at three
//    difficulties, each stream also multiplied by 0.1 and by 10; balanced
//    accuracy on 1000 held-out queries after n = 10 … 400 samples (median
//    over seeds), the Brier score of P(e|x), splits, merges and components
//    per class after 400 (means over seeds); the Bayes classifier's balanced
//    accuracy on the same queries for reference.
// 2. Real features: the supervoxels of the mOSD recordings (crop, segment,
//    describe at the defaults), labelled "on an object" (effect: most of its
//    points have an object label, ≥ 10) or "on the table"; leave one scene
//    out (the before/after pairs are one scene each), the other scenes'
//    supervoxels shuffled by a seed and learnt online, the held-out scene's
//    supervoxels as queries. Skipped, saying so, without the data.
//
//   affmap_cmm_estimators_bench [--seeds N] [--data DIR] [--json FILE] [--part synthetic|real|all]
//
// --seeds: synthetic streams per row, and shuffles per held-out scene (8).
// Prints Markdown tables (the README's).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/cmm/model.h"
#include "engine/core/error.h"
#include "engine/perception/cloud_io.h"
#include "engine/perception/features.h"
#include "engine/perception/supervoxels.h"
#include "engine/perception/workspace.h"
#include "tests/engine/cmm/synthetic.h"

namespace {

using namespace affmap;
using engine::cmm::CovarianceEstimator;
using engine::cmm::DensityUnit;
using engine::cmm::Model;
using engine::cmm::Options;
using Stream = engine::cmm::testing::Stream;

const std::vector<std::size_t> kCheckpoints = {10, 25, 50, 100, 200, 400};

struct Estimator {
  std::string name;
  Options options;
  /// Only on unscaled streams (a sensitivity row).
  bool unscaled_only = false;
};

std::vector<Estimator> estimators() {
  std::vector<Estimator> out;
  for (double c : {0.001, 0.01, 0.05, 0.1}) {
    Options o;
    o.initial_variance = c;
    char name[32];
    std::snprintf(name, sizeof name, "paper c=%g", c);
    out.push_back({name, o});
  }
  Options prior;
  prior.covariance = CovarianceEstimator::prior;
  out.push_back({"prior", prior});
  Options data = prior;
  data.density_unit = DensityUnit::data;
  out.push_back({"prior, data unit", data});
  for (double strength : {0.5, 2.0}) {
    Options o = prior;
    o.prior_strength = strength;
    out.push_back({strength < 1 ? "prior, ν₀ = p/2" : "prior, ν₀ = 2p", o, true});
  }
  return out;
}

/// What one training run measured.
struct Run {
  std::vector<double> accuracy;  // per checkpoint (NaN: not reached)
  std::vector<double> brier;     // per checkpoint
  double splits = 0, merges = 0, components_e = 0, components_n = 0;
};

double balanced_accuracy(const Eigen::VectorXd& p, const std::vector<core::Label>& labels) {
  double tp = 0, fn = 0, tn = 0, fp = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const bool yes = p[static_cast<Eigen::Index>(i)] > 0.5;
    if (labels[i] == core::Label::effect) (yes ? tp : fn) += 1; else (yes ? fp : tn) += 1;
  }
  return 0.5 * (tp / (tp + fn) + tn / (tn + fp));
}

/// Mean squared error of P(e|x) against the 0/1 truth, the classes weighted
/// equally (0.25 for P = 0.5 everywhere).
double balanced_brier(const Eigen::VectorXd& p, const std::vector<core::Label>& labels) {
  double sum[2] = {0, 0}, count[2] = {0, 0};
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const int c = core::to_int(labels[i]);
    const double e = p[static_cast<Eigen::Index>(i)] - c;
    sum[c] += e * e;
    count[c] += 1;
  }
  return 0.5 * (sum[0] / count[0] + sum[1] / count[1]);
}

Run run(const Options& options, const Stream& train, const Eigen::MatrixXf& queries,
        const std::vector<core::Label>& query_labels) {
  Model model(static_cast<std::size_t>(queries.rows()), options);
  Run r;
  std::size_t next = 0;
  for (std::size_t i = 0; i < train.features.size() && next < kCheckpoints.size(); ++i) {
    model.add(train.features[i], train.labels[i]);
    if (i + 1 != kCheckpoints[next]) continue;
    const Eigen::VectorXd p = model.evaluate(queries).probability;
    r.accuracy.push_back(balanced_accuracy(p, query_labels));
    r.brier.push_back(balanced_brier(p, query_labels));
    ++next;
  }
  while (r.accuracy.size() < kCheckpoints.size()) {
    r.accuracy.push_back(NAN);
    r.brier.push_back(NAN);
  }
  r.splits = static_cast<double>(model.statistics().splits);
  r.merges = static_cast<double>(model.statistics().merges);
  r.components_e = static_cast<double>(model.component_count(core::Label::effect));
  r.components_n = static_cast<double>(model.component_count(core::Label::no_effect));
  return r;
}

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / static_cast<double>(v.size());
}

/// Runs of one estimator on one kind of stream, over seeds/folds.
struct Row {
  std::string label;
  std::vector<Run> runs;

  nlohmann::json summary() const {
    nlohmann::json accuracy = nlohmann::json::object(), brier = nlohmann::json::object();
    for (std::size_t c = 0; c < kCheckpoints.size(); ++c) {
      std::vector<double> a, b;
      for (const Run& r : runs) a.push_back(r.accuracy[c]), b.push_back(r.brier[c]);
      accuracy[std::to_string(kCheckpoints[c])] = median(a);
      brier[std::to_string(kCheckpoints[c])] = median(b);
    }
    std::vector<double> s, m, ce, cn;
    for (const Run& r : runs) {
      s.push_back(r.splits), m.push_back(r.merges);
      ce.push_back(r.components_e), cn.push_back(r.components_n);
    }
    return {{"label", label}, {"runs", runs.size()}, {"median_balanced_accuracy", accuracy},
            {"median_brier", brier}, {"mean_splits", mean(s)}, {"mean_merges", mean(m)},
            {"mean_components_effect", mean(ce)}, {"mean_components_no_effect", mean(cn)}};
  }
};

void print_header(const char* first) {
  std::printf("| %s |", first);
  for (std::size_t n : kCheckpoints) std::printf(" %zu |", n);
  std::printf(" Brier 50 / 400 | splits / merges | components e / ē |\n|---|");
  for (std::size_t i = 0; i < kCheckpoints.size() + 3; ++i) std::printf("---|");
  std::printf("\n");
}

void print_row(const Row& row) {
  const nlohmann::json s = row.summary();
  std::printf("| %s |", row.label.c_str());
  for (std::size_t n : kCheckpoints) {
    const double a = s["median_balanced_accuracy"][std::to_string(n)].get<double>();
    if (std::isnan(a)) std::printf(" – |"); else std::printf(" %.2f |", a);
  }
  std::printf(" %.3f / %.3f | %.1f / %.1f | %.1f / %.1f |\n",
              s["median_brier"]["50"].get<double>(), s["median_brier"]["400"].get<double>(),
              s["mean_splits"].get<double>(), s["mean_merges"].get<double>(),
              s["mean_components_effect"].get<double>(),
              s["mean_components_no_effect"].get<double>());
  std::fflush(stdout);
}

Eigen::MatrixXf as_matrix(const Stream& s) { return engine::cmm::testing::as_matrix(s.features); }

nlohmann::json synthetic_part(int seeds) {
  struct Level {
    const char* name;
    double between;
  };
  const Level levels[] = {{"easy", 0.03}, {"medium", 0.02}, {"hard", 0.015}};
  const float scales[] = {1.0f, 0.1f, 10.0f};
  nlohmann::json out = nlohmann::json::array();
  for (const Level& level : levels) {
    engine::cmm::testing::MixtureSpec spec;
    spec.between = level.between;
    // Bayes classifier on the queries of every seed.
    std::vector<double> oracle;
    for (int seed = 0; seed < seeds; ++seed) {
      engine::cmm::testing::Mixture mixture(spec, 1000 + static_cast<unsigned>(seed));
      mixture.draw(400);
      const Stream q = mixture.draw(1000);
      Eigen::VectorXd p(static_cast<Eigen::Index>(q.features.size()));
      for (std::size_t i = 0; i < q.features.size(); ++i) {
        p[static_cast<Eigen::Index>(i)] = mixture.oracle_says_effect(q.features[i]) ? 1.0 : 0.0;
      }
      oracle.push_back(balanced_accuracy(p, q.labels));
    }
    std::printf("\n**%s** (blob means drawn with a deviation of %.3f per coordinate around one "
                "centre, blobs' RMS deviation %.2f, anisotropy %.0f; 2 effect and 3 no-effect "
                "blobs; Bayes classifier %.2f), median balanced accuracy over %d seeds after n "
                "samples:\n\n",
                level.name, spec.between, spec.within, spec.anisotropy, median(oracle), seeds);
    print_header("estimator, scale");
    for (const Estimator& e : estimators()) {
      for (float scale : scales) {
        char label[96];
        if (e.unscaled_only && scale != 1.0f) continue;
        std::snprintf(label, sizeof label, "%s, ×%g", e.name.c_str(), static_cast<double>(scale));
        Row row{label, {}};
        for (int seed = 0; seed < seeds; ++seed) {
          engine::cmm::testing::Mixture mixture(spec, 1000 + static_cast<unsigned>(seed));
          const Stream train = mixture.draw(400, scale);
          const Stream q = mixture.draw(1000, scale);
          Options o = e.options;
          o.seed = static_cast<std::uint64_t>(seed);
          row.runs.push_back(run(o, train, as_matrix(q), q.labels));
        }
        print_row(row);
        nlohmann::json s = row.summary();
        s["level"] = level.name;
        s["estimator"] = e.name;
        s["scale"] = scale;
        s["bayes_balanced_accuracy"] = median(oracle);
        out.push_back(s);
      }
    }
  }
  return out;
}

/// One mOSD recording's supervoxels: features (48 × N) and labels.
struct Recording {
  std::string name;
  Eigen::MatrixXf features;
  std::vector<core::Label> labels;
};

Recording describe_recording(const std::string& path) {
  namespace perception = engine::perception;
  Recording r;
  r.name = std::filesystem::path(path).stem().string();
  const core::Cloud cloud = perception::load_cloud(path);
  const core::Cloud cropped = perception::crop(cloud, perception::WorkspaceBox{});
  const perception::SupervoxelOptions sv;
  perception::FeatureOptions fo;
  fo.fpfh_radius = sv.seed_resolution;
  const core::Segmentation s = perception::segment(cropped, sv);
  r.features = perception::describe(cropped, s, fo);
  for (const core::Segment& seg : s.segments) {
    std::size_t objects = 0, labelled = 0;
    for (std::uint32_t i : seg.point_indices) {
      labelled += cloud.labels[i] != 0;
      objects += cloud.labels[i] >= 10;
    }
    r.labels.push_back(2 * objects > labelled ? core::Label::effect : core::Label::no_effect);
  }
  return r;
}

/// The scene of an mOSD recording: each before/after pair is one scene.
std::string scene_of(const std::string& name) {
  static const std::map<std::string, std::string> pairs = {
      {"learn7", "learn6"}, {"learn10", "learn9"}, {"learn12", "learn11"}, {"learn15", "learn14"}};
  const auto it = pairs.find(name);
  return it == pairs.end() ? name : it->second;
}

nlohmann::json real_part(const std::string& data, int seeds) {
  if (!std::filesystem::is_directory(data)) {
    std::printf("\nreal features: skipped, no mOSD recordings at %s (the shared real data is "
                "absent)\n", data.c_str());
    return nullptr;
  }
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(data)) {
    if (e.path().extension() == ".pcd") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  std::vector<Recording> recordings;
  std::map<std::string, std::vector<std::size_t>> scenes;
  std::size_t objects = 0, total = 0;
  for (const std::string& f : files) {
    recordings.push_back(describe_recording(f));
    scenes[scene_of(recordings.back().name)].push_back(recordings.size() - 1);
    for (core::Label l : recordings.back().labels) objects += l == core::Label::effect, ++total;
  }
  std::printf("\n**mOSD supervoxels** (%zu recordings, %zu scenes, %zu supervoxels, %.0f %% on "
              "objects): leave one scene out × %d shuffles, median balanced accuracy on the "
              "held-out scene after n samples:\n\n",
              recordings.size(), scenes.size(), total,
              100.0 * static_cast<double>(objects) / static_cast<double>(total), seeds);
  print_header("estimator");
  nlohmann::json out = nlohmann::json::array();
  for (const Estimator& e : estimators()) {
    Row row{e.name, {}};
    for (const auto& [scene, held_out] : scenes) {
      Stream pool, queries;
      for (std::size_t r = 0; r < recordings.size(); ++r) {
        const bool is_query = std::find(held_out.begin(), held_out.end(), r) != held_out.end();
        Stream& into = is_query ? queries : pool;
        for (Eigen::Index j = 0; j < recordings[r].features.cols(); ++j) {
          into.features.push_back(recordings[r].features.col(j));
          into.labels.push_back(recordings[r].labels[static_cast<std::size_t>(j)]);
        }
      }
      for (int seed = 0; seed < seeds; ++seed) {
        // Fisher–Yates with our own draws (std::shuffle differs between libraries).
        std::mt19937_64 rng(static_cast<std::uint64_t>(seed) * 7919u + 17u);
        std::vector<std::size_t> order(pool.features.size());
        for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
        for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
        Stream train;
        for (std::size_t i = 0; i < std::min<std::size_t>(400, order.size()); ++i) {
          train.features.push_back(pool.features[order[i]]);
          train.labels.push_back(pool.labels[order[i]]);
        }
        Options o = e.options;
        o.seed = static_cast<std::uint64_t>(seed);
        row.runs.push_back(run(o, train, as_matrix(queries), queries.labels));
      }
    }
    print_row(row);
    nlohmann::json s = row.summary();
    s["estimator"] = e.name;
    out.push_back(s);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = AFFMAP_SHARED_DATA_DIR "/mosd", json_out, part = "all";
  int seeds = 8;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--data")) data = argv[i + 1];
    else if (!std::strcmp(argv[i], "--seeds")) seeds = std::max(1, std::atoi(argv[i + 1]));
    else if (!std::strcmp(argv[i], "--json")) json_out = argv[i + 1];
    else if (!std::strcmp(argv[i], "--part")) part = argv[i + 1];
    else part = "";
  }
  if (argc % 2 == 0 || (part != "all" && part != "synthetic" && part != "real")) {
    std::fprintf(stderr,
                 "usage: %s [--seeds N] [--data DIR] [--json FILE] [--part synthetic|real|all]\n",
                 argv[0]);
    return 2;
  }
  nlohmann::json out;
  try {
    if (part != "real") out["synthetic"] = synthetic_part(seeds);
    if (part != "synthetic") out["real"] = real_part(data, seeds);
  } catch (const Error& e) {
    std::fprintf(stderr, "cmm estimators bench: %s\n", e.what());
    return 1;
  }
  if (!json_out.empty()) std::ofstream(json_out) << out.dump(2) << "\n";
  return 0;
}
