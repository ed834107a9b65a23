// The classifier's per-iteration work during a run: learn one 48-d sample,
// then score the 500 supervoxels of the scene (probability, confidence,
// uncertainty and choice weight). Measured at 100, 200 and 400 samples of a
// stream with several blobs per class, as an exploration produces.
//
// Each measurement replays the 10 iterations ending at that sample count from
// a snapshot taken just before them (the copy is not timed), so the figure is
// the mean of 10 consecutive iterations, splits and merges included.
//
// Every benchmark runs with the seed paper's covariance estimator and, as
// .../prior, with the prior estimator (engine/cmm/covariance_prior.h), which
// also updates the class moments and Ψ and re-estimates the class's
// components after each sample.

#include <random>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

#include "engine/cmm/model.h"
#include "tests/engine/cmm/synthetic.h"

namespace {

using affmap::core::Feature;
using affmap::core::Label;
using affmap::engine::cmm::CovarianceEstimator;
using affmap::engine::cmm::Model;
using affmap::engine::cmm::Options;

constexpr std::size_t kDim = 48;
constexpr std::size_t kSupervoxels = 500;
constexpr std::size_t kWindow = 10;

struct Data {
  std::vector<Feature> features;
  std::vector<Label> labels;
  Eigen::MatrixXf scene;
};

const Data& data() {
  static const Data d = [] {
    std::mt19937 rng(2024);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::normal_distribution<float> noise(0.0f, 0.06f);
    std::vector<Feature> means;
    for (int b = 0; b < 8; ++b) {
      Feature m(kDim);
      for (auto& v : m) v = unit(rng);
      means.push_back(m);
    }
    auto draw = [&](std::size_t blob) {
      Feature f = means[blob];
      for (auto& v : f) v += noise(rng);
      return f;
    };
    Data out;
    std::uniform_int_distribution<std::size_t> pick(0, means.size() - 1);
    for (std::size_t i = 0; i < 400; ++i) {
      const std::size_t blob = pick(rng);
      out.features.push_back(draw(blob));
      out.labels.push_back(blob < 3 ? Label::effect : Label::no_effect);  // effects rarer
    }
    out.scene.resize(kDim, kSupervoxels);
    for (std::size_t j = 0; j < kSupervoxels; ++j) out.scene.col(static_cast<Eigen::Index>(j)) = draw(pick(rng));
    return out;
  }();
  return d;
}

Options options_for(std::int64_t estimator) {
  Options o;
  if (estimator == 1) o.covariance = CovarianceEstimator::prior;
  return o;
}

void BM_Iteration(benchmark::State& state) {
  const auto samples = static_cast<std::size_t>(state.range(0));
  const Data& d = data();
  Model snapshot(kDim, options_for(state.range(1)));
  for (std::size_t i = 0; i + kWindow < samples; ++i) snapshot.add(d.features[i], d.labels[i]);
  for (auto _ : state) {
    state.PauseTiming();
    Model model = snapshot;
    state.ResumeTiming();
    for (std::size_t i = samples - kWindow; i < samples; ++i) {
      model.add(d.features[i], d.labels[i]);
      benchmark::DoNotOptimize(model.evaluate(d.scene));
    }
  }
  state.counters["per_iteration"] = benchmark::Counter(
      static_cast<double>(kWindow * state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  Model final_model = snapshot;
  for (std::size_t i = samples - kWindow; i < samples; ++i) final_model.add(d.features[i], d.labels[i]);
  state.counters["components"] = static_cast<double>(final_model.components().size());
}
// Args: samples, estimator (0 paper, 1 prior).
BENCHMARK(BM_Iteration)
    ->ArgsProduct({{100, 200, 400}, {0, 1}})
    ->ArgNames({"samples", "prior"})
    ->Unit(benchmark::kMillisecond);

// The same on two overlapping mixtures (the estimators bench's "easy"
// stream), where both classes keep several components and split and merge
// often: the prior estimator re-estimates every component of the sample's
// class after each sample. Args: samples, estimator.
void BM_IterationOverlapping(benchmark::State& state) {
  const auto samples = static_cast<std::size_t>(state.range(0));
  static const auto stream = [] {
    affmap::engine::cmm::testing::MixtureSpec spec;
    spec.between = 0.03;
    affmap::engine::cmm::testing::Mixture mixture(spec, 1000);
    return std::make_pair(mixture.draw(400), mixture.draw(kSupervoxels));
  }();
  const auto& [train, scene] = stream;
  const Eigen::MatrixXf points = affmap::engine::cmm::testing::as_matrix(scene.features);
  Model snapshot(kDim, options_for(state.range(1)));
  for (std::size_t i = 0; i + kWindow < samples; ++i) {
    snapshot.add(train.features[i], train.labels[i]);
  }
  for (auto _ : state) {
    state.PauseTiming();
    Model model = snapshot;
    state.ResumeTiming();
    for (std::size_t i = samples - kWindow; i < samples; ++i) {
      model.add(train.features[i], train.labels[i]);
      benchmark::DoNotOptimize(model.evaluate(points));
    }
  }
  state.counters["per_iteration"] = benchmark::Counter(
      static_cast<double>(kWindow * state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["components"] = static_cast<double>(snapshot.components().size());
}
BENCHMARK(BM_IterationOverlapping)
    ->ArgsProduct({{400}, {0, 1}})
    ->ArgNames({"samples", "prior"})
    ->Unit(benchmark::kMillisecond);

// The two halves apart, at 400 samples.
void BM_Add(benchmark::State& state) {
  const Data& d = data();
  Model snapshot(kDim, options_for(state.range(0)));
  for (std::size_t i = 0; i + 1 < 400; ++i) snapshot.add(d.features[i], d.labels[i]);
  for (auto _ : state) {
    state.PauseTiming();
    Model model = snapshot;
    state.ResumeTiming();
    model.add(d.features[399], d.labels[399]);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Add)->Arg(0)->Arg(1)->ArgName("prior")->Unit(benchmark::kMicrosecond);

void BM_Evaluate500(benchmark::State& state) {
  const Data& d = data();
  Model model(kDim, options_for(state.range(0)));
  for (std::size_t i = 0; i < 400; ++i) model.add(d.features[i], d.labels[i]);
  for (auto _ : state) benchmark::DoNotOptimize(model.evaluate(d.scene));
  state.counters["components"] = static_cast<double>(model.components().size());
}
BENCHMARK(BM_Evaluate500)->Arg(0)->Arg(1)->ArgName("prior")->Unit(benchmark::kMicrosecond);

// What a moved Ψ costs per component: Σ from the cached scatter, its
// Cholesky factor and L⁻¹ (48-d).
void BM_Reestimate(benchmark::State& state) {
  const Data& d = data();
  std::vector<const Feature*> members;
  for (std::size_t i = 0; i < 100; ++i) members.push_back(&d.features[i]);
  const Eigen::MatrixXd psi = 0.01 * Eigen::MatrixXd::Identity(kDim, kDim);
  const auto rule = affmap::engine::cmm::CovarianceRule::prior(psi, static_cast<double>(kDim));
  const auto g = affmap::engine::cmm::Gaussian::estimate(members, rule);
  for (auto _ : state) benchmark::DoNotOptimize(g.reestimated(rule));
}
BENCHMARK(BM_Reestimate)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
