#pragma once
// A scripted world for tests of the exploration without perception or robot:
// 12 supervoxels with 2-d features that move slightly from scene to scene.
// Supervoxels 6..11 afford the effect (the first feature says so); the
// second feature marks i % 3 == 0 (a scripted "push" for composite tests).
// Spreads are small so that densities are well above 1 (see cmm::Model).

#include <cstdint>
#include <random>

#include "engine/explore/effect_detector.h"
#include "engine/explore/scene.h"

namespace affmap::testing {

constexpr std::size_t kScriptedSegments = 12;

inline bool scripted_truth(std::size_t segment) { return segment >= 6; }

/// The scene of observation k (its stamp): a function of k only.
inline engine::explore::Scene describe_scripted(core::Observation observation) {
  std::mt19937 rng(static_cast<unsigned>(observation.stamp * 1000));
  std::normal_distribution<float> noise(0.0f, 0.002f);
  engine::explore::Scene scene;
  scene.segmentation.segments.resize(kScriptedSegments);
  scene.features.resize(2, kScriptedSegments);
  for (std::size_t i = 0; i < kScriptedSegments; ++i) {
    core::Segment& s = scene.segmentation.segments[i];
    s.id = static_cast<std::uint32_t>(i);
    s.centroid = Eigen::Vector3f(float(i), 0.0f, 1.0f);
    s.point_indices = {static_cast<std::uint32_t>(i)};
    const float spread = 0.004f * float(i % 6);
    const auto c = static_cast<Eigen::Index>(i);
    scene.features(0, c) = (scripted_truth(i) ? 0.8f : 0.2f) + spread + noise(rng);
    scene.features(1, c) = (i % 3 == 0 ? 0.8f : 0.2f) + spread + noise(rng);
  }
  scene.observation = std::move(observation);
  return scene;
}

/// Observation k: one point per supervoxel.
inline core::Observation scripted_observation(double stamp) {
  core::Observation o;
  o.stamp = stamp;
  o.cloud.width = kScriptedSegments;
  o.cloud.points.resize(kScriptedSegments);
  return o;
}

/// Labels from the script's truth (a test double: real detectors see only clouds).
class ScriptedDetector final : public engine::explore::EffectDetector {
 public:
  engine::explore::Detection detect(const engine::explore::EffectEvidence& e) override {
    return engine::explore::Detection::of(scripted_truth(e.target.id));
  }
};

}  // namespace affmap::testing
