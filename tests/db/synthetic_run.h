#pragma once
// A scripted run for the store's tests and the crash driver: a seeded
// synthetic 48-d stream, a CMM model learning it, and a run-side generator
// (standing for the Explorer's) whose draws choose the sample, so that a
// resume that did not restore the run-side state exactly would diverge.

#include <cstdint>
#include <random>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "db/store.h"
#include "engine/cmm/model.h"

namespace affmap::db::testing {

constexpr std::size_t kDimension = 48;

/// Candidate k of iteration i: a point of one of 6 blobs (2 with the
/// effect), a function of (seed, i, k) only.
inline core::Feature candidate(std::uint64_t seed, std::int64_t i, unsigned k, core::Label* label) {
  std::mt19937_64 rng(seed * 1000003u + static_cast<std::uint64_t>(i) * 7919u + k);
  const unsigned blob = static_cast<unsigned>(rng() % 6);
  std::mt19937_64 centre(seed + blob * 104729u);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  core::Feature f(static_cast<Eigen::Index>(kDimension));
  for (Eigen::Index d = 0; d < f.size(); ++d) f[d] = unit(centre);
  for (Eigen::Index d = 0; d < f.size(); ++d) f[d] += noise(rng);
  *label = blob < 2 ? core::Label::effect : core::Label::no_effect;
  return f;
}

inline std::string rng_state(const std::mt19937_64& rng) {
  std::ostringstream out;
  out << rng;
  return out.str();
}

inline std::mt19937_64 rng_from_state(const std::string& text) {
  std::mt19937_64 rng;
  std::istringstream in(text);
  in >> rng;
  return rng;
}

/// The run: model + run-side generator + counters.
class SyntheticRun {
 public:
  explicit SyntheticRun(std::uint64_t seed)
      : seed_(seed), model_(kDimension, options(seed)), explorer_(seed ^ 0x9e3779b97f4a7c15ull) {}

  /// Continues from what the store gives back.
  SyntheticRun(std::uint64_t seed, const ResumeState& resume)
      : SyntheticRun(seed) {
    next_ = resume.next_iteration;
    if (resume.model) model_ = *resume.model;
    if (resume.next_iteration > 1) {
      explorer_ = rng_from_state(resume.state.at("explorer_rng").get<std::string>());
      positives_ = resume.state.at("positives").get<std::int64_t>();
    }
  }

  static engine::cmm::Options options(std::uint64_t seed) {
    engine::cmm::Options o;
    o.seed = seed;
    return o;
  }

  /// Performs the next iteration: the generator picks one of 4 candidates
  /// (every 7th iteration the action "fails" and nothing is learned).
  IterationRecord step() {
    IterationRecord r;
    r.iteration = next_++;
    const unsigned pick = static_cast<unsigned>(explorer_() % 4);
    if (r.iteration % 7 != 6) {
      SampleRecord s;
      s.sample.feature = candidate(seed_, r.iteration, pick, &s.sample.label);
      s.sample.source = r.iteration < 5 ? core::LabelSource::bootstrap : core::LabelSource::detector;
      s.action.primitive = core::Primitive::push;
      s.action.target = {0.1f * static_cast<float>(pick), 0.25f, 0.9f};
      s.action.normal = {0.0f, 0.0f, 1.0f};
      s.action.segment_id = pick;
      s.outcome.duration = 1.5;
      s.details = {{"changed_points", static_cast<int>(pick) * 10}};
      model_.add(s.sample.feature, s.sample.label);
      if (s.sample.label == core::Label::effect) ++positives_;
      r.sample = s;
    } else {
      r.events.push_back({"run", "unreachable", {{"segment", pick}}, std::nullopt});
    }
    r.metrics = {{"positives", static_cast<double>(positives_)},
                 {"probability_0", model_.probability(candidate(seed_, 0, 0, &scratch_))},
                 {"undefined", std::nullopt}};
    r.state = {{"explorer_rng", rng_state(explorer_)}, {"positives", positives_}};
    return r;
  }

  const engine::cmm::Model& model() const { return model_; }
  engine::cmm::Model& model() { return model_; }
  std::int64_t next_iteration() const { return next_; }
  const std::mt19937_64& explorer() const { return explorer_; }

 private:
  std::uint64_t seed_;
  engine::cmm::Model model_;
  std::mt19937_64 explorer_;
  std::int64_t next_ = 1;
  std::int64_t positives_ = 0;
  core::Label scratch_ = core::Label::no_effect;
};

}  // namespace affmap::db::testing
