#include "engine/cmm/options.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/options_json.h"

namespace affmap::engine::cmm {
namespace {

using core::show;

}  // namespace

void Options::validate() const {
  if (!(alpha > 0.0 && alpha < 1.0)) {
    throw Error("cmm option alpha must be in (0, 1), got " + show(alpha));
  }
  if (k_max < 1 || k_max > 64) {
    throw Error("cmm option k_max must be in [1, 64], got " + std::to_string(k_max));
  }
  if (!(initial_variance > 0.0 && initial_variance <= 1e6) || !std::isfinite(initial_variance)) {
    throw Error("cmm option initial_variance must be in (0, 1e6], got " + show(initial_variance));
  }
  if (!(prior_strength >= 0.05 && prior_strength <= 100.0)) {
    throw Error("cmm option prior_strength must be in [0.05, 100], got " + show(prior_strength));
  }
  if (covariance != CovarianceEstimator::paper && covariance != CovarianceEstimator::prior) {
    throw Error("cmm option covariance has an invalid value " +
                std::to_string(static_cast<int>(covariance)));
  }
  if (density_unit != DensityUnit::feature && density_unit != DensityUnit::data) {
    throw Error("cmm option density_unit has an invalid value " +
                std::to_string(static_cast<int>(density_unit)));
  }
}

const char* to_string(CovarianceEstimator estimator) {
  return estimator == CovarianceEstimator::prior ? "prior" : "paper";
}

const char* to_string(DensityUnit unit) { return unit == DensityUnit::data ? "data" : "feature"; }

CovarianceEstimator covariance_estimator_from_string(const std::string& name) {
  if (name == "paper") return CovarianceEstimator::paper;
  if (name == "prior") return CovarianceEstimator::prior;
  throw Error("cmm option covariance must be \"paper\" or \"prior\", got \"" + name + "\"");
}

DensityUnit density_unit_from_string(const std::string& name) {
  if (name == "feature") return DensityUnit::feature;
  if (name == "data") return DensityUnit::data;
  throw Error("cmm option density_unit must be \"feature\" or \"data\", got \"" + name + "\"");
}

nlohmann::json to_json(const Options& options) {
  return {{"alpha", core::as_written(options.alpha)},
          {"k_max", core::as_written(options.k_max)},
          {"covariance", to_string(options.covariance)},
          {"initial_variance", core::as_written(options.initial_variance)},
          {"prior_strength", core::as_written(options.prior_strength)},
          {"density_unit", to_string(options.density_unit)},
          {"seed", core::as_written(options.seed)}};
}

Options options_from_json(const nlohmann::json& json) {
  Options options;
  using Field = core::OptionField;
  core::read_options(
      json, "cmm",
      {{"alpha", &options.alpha},
       {"k_max", Field::Integer{&options.k_max, 1, 64}},
       {"covariance", Field::Named{[&](const std::string& name) {
          options.covariance = covariance_estimator_from_string(name);
        }}},
       {"initial_variance", &options.initial_variance},
       {"prior_strength", &options.prior_strength},
       {"density_unit",
        Field::Named{[&](const std::string& name) { options.density_unit = density_unit_from_string(name); }}},
       {"seed", &options.seed}});
  options.validate();
  return options;
}

}  // namespace affmap::engine::cmm
