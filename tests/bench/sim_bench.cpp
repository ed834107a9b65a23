// The simulator's per-iteration costs on the full kitchen: rendering one
// 512 × 424 Kinect v2 frame with its noise, and executing each primitive
// (physics only, no pacing). Each primitive starts from a fresh copy of the
// scene (the copy is not timed).

#include <string>

#include <benchmark/benchmark.h>

#include "robot/sim/internal/hash.h"
#include "robot/sim/physics.h"
#include "robot/sim/scene_json.h"
#include "robot/sim/sim_robot.h"
#include "robot/sim/virtual_kinect.h"

namespace {

using affmap::core::Primitive;
using namespace affmap::robot::sim;

const Scene& kitchen() {
  static const Scene scene = load_scene(std::string(AFFMAP_SOURCE_DIR) + "/configs/scenes/kitchen.json");
  return scene;
}

Eigen::Vector3f base_of(const Scene& scene, const char* name) {
  return scene.objects[scene.find(name)].pose.translation();
}

void BM_RenderFrame(benchmark::State& state) {
  const VirtualKinect kinect{KinectOptions{}};
  std::uint64_t frame = 0;
  for (auto _ : state) {
    Frame f = kinect.render(kitchen(), 0.0, 1, frame++);
    benchmark::DoNotOptimize(f.cloud.points.data());
  }
}
BENCHMARK(BM_RenderFrame)->Unit(benchmark::kMillisecond);

void run_primitive(benchmark::State& state, Primitive primitive, const Eigen::Vector3f& target,
                   const Eigen::Vector3f& normal) {
  const Physics physics{PhysicsOptions{}};
  affmap::robot::sim::internal::Rng rng(7);
  for (auto _ : state) {
    state.PauseTiming();
    Scene scene = kitchen();
    state.ResumeTiming();
    Effect effect = physics.apply(scene, primitive, target, normal, affmap::core::Arm::automatic, 0.0, rng);
    benchmark::DoNotOptimize(effect.moved.data());
  }
}

void BM_Push(benchmark::State& state) {  // the top bowl: the pile comes apart
  run_primitive(state, Primitive::push, base_of(kitchen(), "bowl_3") + Eigen::Vector3f(-0.078f, 0, 0.045f),
                -Eigen::Vector3f::UnitX());
}
BENCHMARK(BM_Push)->Unit(benchmark::kMillisecond);

void BM_Press(benchmark::State& state) {  // the yellow cap
  run_primitive(state, Primitive::press, Eigen::Vector3f(0.743f, -0.27f, 0.85f), -Eigen::Vector3f::UnitX());
}
BENCHMARK(BM_Press)->Unit(benchmark::kMillisecond);

void BM_Lift(benchmark::State& state) {  // a wooden cube
  run_primitive(state, Primitive::lift, base_of(kitchen(), "wooden_cube_1") + Eigen::Vector3f(0, 0, 0.045f),
                Eigen::Vector3f::UnitZ());
}
BENCHMARK(BM_Lift)->Unit(benchmark::kMillisecond);

void BM_GroundTruthFullFrame(benchmark::State& state) {
  SimRobot robot(kitchen(), SimOptions{});
  const affmap::core::Observation observation = robot.observe();
  for (auto _ : state) {
    auto truth = robot.ground_truth("push", observation.cloud);
    benchmark::DoNotOptimize(truth.data());
  }
}
BENCHMARK(BM_GroundTruthFullFrame)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
