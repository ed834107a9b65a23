#include "server/cli/cmm_command.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "engine/cmm/model.h"
#include "engine/core/error.h"
#include "server/cli/csv.h"

namespace affmap::server::cli {
namespace {

using engine::cmm::Model;
using engine::cmm::Options;

struct TrainArgs {
  std::string samples;
  std::string queries;
  std::string out;
  Options options;
  std::string covariance = engine::cmm::to_string(Options{}.covariance);
  std::string density_unit = engine::cmm::to_string(Options{}.density_unit);
};

struct PredictArgs {
  std::string model;
  std::string queries;
  bool all_scores = false;
};

/// Balanced accuracy at threshold 0.5 (p > 0.5 predicts the effect), or
/// nullopt when the queries lack one of the classes.
std::optional<double> balanced_accuracy(const Model& model, const Eigen::MatrixXf& queries,
                                        const std::vector<core::Label>& labels) {
  const Eigen::VectorXd p = model.evaluate(queries).probability;
  double tp = 0, fn = 0, tn = 0, fp = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const bool predicted = p[static_cast<Eigen::Index>(i)] > 0.5;
    if (labels[i] == core::Label::effect) {
      (predicted ? tp : fn) += 1;
    } else {
      (predicted ? fp : tn) += 1;
    }
  }
  if (tp + fn == 0 || tn + fp == 0) return std::nullopt;
  return 0.5 * (tp / (tp + fn) + tn / (tn + fp));
}

Eigen::MatrixXf as_matrix(const FeatureTable& table) {
  Eigen::MatrixXf m(static_cast<Eigen::Index>(table.dimension),
                    static_cast<Eigen::Index>(table.features.size()));
  for (std::size_t i = 0; i < table.features.size(); ++i) {
    m.col(static_cast<Eigen::Index>(i)) = table.features[i];
  }
  return m;
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(path + ": cannot open for writing");
  out << text;
  out.close();
  if (!out) throw Error(path + ": write failed");
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error(path + ": read error");
  return text.str();
}

void run_train(TrainArgs args) {
  args.options.covariance = engine::cmm::covariance_estimator_from_string(args.covariance);
  args.options.density_unit = engine::cmm::density_unit_from_string(args.density_unit);
  args.options.validate();
  const FeatureTable samples = read_labelled_csv(args.samples);
  std::optional<FeatureTable> queries;
  Eigen::MatrixXf query_matrix;
  if (!args.queries.empty()) {
    queries = read_labelled_csv(args.queries, samples.dimension);
    query_matrix = as_matrix(*queries);
    std::printf("iteration,seconds,components_e,components_not_e,balanced_accuracy\n");
  }
  Model model(samples.dimension, args.options);
  double seconds = 0.0;  // training time only, cumulative
  for (std::size_t i = 0; i < samples.features.size(); ++i) {
    const auto start = std::chrono::steady_clock::now();
    model.add(samples.features[i], samples.labels[i]);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!queries) continue;
    const auto accuracy = balanced_accuracy(model, query_matrix, queries->labels);
    std::printf("%zu,%.6f,%zu,%zu,", i + 1, seconds, model.component_count(core::Label::effect),
                model.component_count(core::Label::no_effect));
    if (accuracy) std::printf("%.6f", *accuracy);
    std::printf("\n");
  }
  std::fflush(stdout);
  spdlog::info("trained on {} samples ({} effect, {} no effect) in {:.3f} s with the {} covariance "
               "estimator: {} + {} components, {} splits, {} merges",
               model.sample_count(), model.sample_count(core::Label::effect),
               model.sample_count(core::Label::no_effect), seconds,
               engine::cmm::to_string(model.options().covariance),
               model.component_count(core::Label::effect),
               model.component_count(core::Label::no_effect), model.statistics().splits,
               model.statistics().merges);
  if (!args.out.empty()) {
    write_file(args.out, model.to_json().dump(1) + "\n");
    spdlog::info("model written to {}", args.out);
  }
}

void run_predict(const PredictArgs& args) {
  const Model model = Model::from_json_string(read_file(args.model));
  const FeatureTable queries = read_feature_csv(args.queries, model.dimension());
  const engine::cmm::Scores scores = model.evaluate(as_matrix(queries));
  if (args.all_scores) std::printf("probability,confidence,uncertainty,choice_weight\n");
  for (Eigen::Index i = 0; i < scores.probability.size(); ++i) {
    if (args.all_scores) {
      std::printf("%.10g,%.10g,%.10g,%.10g\n", scores.probability[i], scores.confidence[i],
                  scores.uncertainty[i], scores.choice_weight[i]);
    } else {
      std::printf("%.10g\n", scores.probability[i]);
    }
  }
  std::fflush(stdout);
}

}  // namespace

void add_cmm_command(CLI::App& app) {
  CLI::App* cmm = app.add_subcommand("cmm", "Collaborative Mixture Models on CSV feature streams");
  cmm->require_subcommand(1);

  auto train_args = std::make_shared<TrainArgs>();
  CLI::App* train = cmm->add_subcommand(
      "train",
      "Train online in file order (rows: label 0/1, then the feature values). With --queries, "
      "print after every sample: iteration,seconds,components_e,components_not_e,"
      "balanced_accuracy (seconds = cumulative training time; accuracy at threshold 0.5, empty "
      "when the queries lack a class)");
  train->add_option("--samples", train_args->samples, "training samples (CSV)")
      ->required()
      ->check(CLI::ExistingFile);
  train->add_option("--queries", train_args->queries, "labelled queries to score after each sample")
      ->check(CLI::ExistingFile);
  train->add_option("--alpha", train_args->options.alpha, "level of the intersection test")
      ->capture_default_str();
  train->add_option("--kmax", train_args->options.k_max, "maximum components per class")
      ->capture_default_str();
  train->add_option("--covariance", train_args->covariance,
                    "covariance estimator: paper, (S + c*I)/n with c = --initial-variance; or "
                    "prior, (S + nu0*Psi)/(n + nu0) with Psi estimated from the class's samples")
      ->capture_default_str();
  train->add_option("--initial-variance", train_args->options.initial_variance,
                    "paper estimator: variance c of a one-sample component c*I")
      ->capture_default_str();
  train->add_option("--prior-strength", train_args->options.prior_strength,
                    "prior estimator: nu0 / dimension, the weight of Psi in samples per dimension")
      ->capture_default_str();
  train->add_option("--density-unit", train_args->density_unit,
                    "unit of the densities in P(e|x): feature (per unit feature volume) or data "
                    "(features rescaled to a mean variance of 0.01)")
      ->capture_default_str();
  train->add_option("--seed", train_args->options.seed, "seed of the model's generator")
      ->capture_default_str();
  train->add_option("--out", train_args->out, "write the model state (JSON) here");
  train->callback([train_args] { run_train(*train_args); });

  auto predict_args = std::make_shared<PredictArgs>();
  CLI::App* predict = cmm->add_subcommand(
      "predict", "Print P(effect|x) for every query row (label column optional)");
  predict->add_option("--model", predict_args->model, "model state written by train --out")
      ->required()
      ->check(CLI::ExistingFile);
  predict->add_option("--queries", predict_args->queries, "features (CSV)")
      ->required()
      ->check(CLI::ExistingFile);
  predict->add_flag("--all", predict_args->all_scores,
                    "print probability,confidence,uncertainty,choice_weight with a header");
  predict->callback([predict_args] { run_predict(*predict_args); });
}

}  // namespace affmap::server::cli
