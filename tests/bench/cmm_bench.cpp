// The classifier's per-iteration work during a run: learn one 48-d sample,
// then score the 500 supervoxels of the scene (probability, confidence,
// uncertainty and choice weight). Measured at 100, 200 and 400 samples of a
// stream with several blobs per class, as an exploration produces.
//
// Each measurement replays the 10 iterations ending at that sample count from
// a snapshot taken just before them (the copy is not timed), so the figure is
// the mean of 10 consecutive iterations, splits and merges included.

#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "engine/cmm/model.h"

namespace {

using affmap::core::Feature;
using affmap::core::Label;
using affmap::engine::cmm::Model;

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

void BM_Iteration(benchmark::State& state) {
  const auto samples = static_cast<std::size_t>(state.range(0));
  const Data& d = data();
  Model snapshot(kDim);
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
BENCHMARK(BM_Iteration)->Arg(100)->Arg(200)->Arg(400)->Unit(benchmark::kMillisecond);

// The two halves apart, at 400 samples.
void BM_Add(benchmark::State& state) {
  const Data& d = data();
  Model snapshot(kDim);
  for (std::size_t i = 0; i + 1 < 400; ++i) snapshot.add(d.features[i], d.labels[i]);
  for (auto _ : state) {
    state.PauseTiming();
    Model model = snapshot;
    state.ResumeTiming();
    model.add(d.features[399], d.labels[399]);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Add)->Unit(benchmark::kMicrosecond);

void BM_Evaluate500(benchmark::State& state) {
  const Data& d = data();
  Model model(kDim);
  for (std::size_t i = 0; i < 400; ++i) model.add(d.features[i], d.labels[i]);
  for (auto _ : state) benchmark::DoNotOptimize(model.evaluate(d.scene));
  state.counters["components"] = static_cast<double>(model.components().size());
}
BENCHMARK(BM_Evaluate500)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
