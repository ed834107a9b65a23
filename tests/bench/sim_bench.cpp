// The simulator's per-iteration costs on the full kitchen: rendering one
// 512 × 424 Kinect v2 frame with its noise, executing each primitive (MuJoCo,
// no pacing; each from a fresh copy of the settled world, the copy not
// timed), and the ground truth of push and lift (MuJoCo rollouts) for a whole
// frame, asked first and after one push.

#include <string>

#include <benchmark/benchmark.h>

#include "robot/sim/internal/hash.h"
#include "robot/sim/physics.h"
#include "robot/sim/scene_json.h"
#include "robot/sim/sim_robot.h"
#include "robot/sim/virtual_kinect.h"
#include "robot/sim/world.h"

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
  const World settled(kitchen(), PhysicsOptions{});
  for (auto _ : state) {
    state.PauseTiming();
    Scene scene = kitchen();
    World world = settled;
    settled.write_poses(scene);
    state.ResumeTiming();
    Effect effect = physics.apply(world, scene, primitive, target, normal, affmap::core::Arm::automatic, 0.0, rng);
    benchmark::DoNotOptimize(effect.moved.data());
  }
}

void BM_Push(benchmark::State& state) {  // the rim of the innermost of the nested bowls
  run_primitive(state, Primitive::push, base_of(kitchen(), "bowl_3") + Eigen::Vector3f(-0.069f, 0, 0.054f),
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

/// The truth of `affordance` for a whole frame, asked of a fresh robot
/// (`after_push` false) or after its first answer and one push of the wooden
/// cube (what an iteration of a run asks).
void ground_truth(benchmark::State& state, const char* affordance, bool after_push) {
  for (auto _ : state) {
    state.PauseTiming();
    SimRobot robot(kitchen(), SimOptions{});
    affmap::core::Observation observation = robot.observe();
    if (after_push) {
      robot.ground_truth(affordance, observation.cloud);
      affmap::core::Action push;
      push.primitive = Primitive::push;
      const Eigen::Isometry3f camera_from_world = robot.world_from_camera().inverse(Eigen::Isometry);
      push.target = camera_from_world * (base_of(robot.scene(), "wooden_cube_2") + Eigen::Vector3f(-0.023f, 0, 0.022f));
      push.normal = camera_from_world.linear() * -Eigen::Vector3f::UnitX();
      robot.execute(push);
      observation = robot.observe();
    }
    const std::size_t before = robot.truth_rollouts();
    state.ResumeTiming();
    auto truth = robot.ground_truth(affordance, observation.cloud);
    benchmark::DoNotOptimize(truth.data());
    state.PauseTiming();
    state.counters["rollouts"] = static_cast<double>(robot.truth_rollouts() - before);
    state.ResumeTiming();
  }
}

void BM_PushTruthFirstFrame(benchmark::State& state) { ground_truth(state, "push", false); }
void BM_PushTruthAfterAPush(benchmark::State& state) { ground_truth(state, "push", true); }
void BM_LiftTruthFirstFrame(benchmark::State& state) { ground_truth(state, "lift", false); }
void BM_LiftTruthAfterAPush(benchmark::State& state) { ground_truth(state, "lift", true); }
BENCHMARK(BM_PushTruthFirstFrame)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PushTruthAfterAPush)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_LiftTruthFirstFrame)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_LiftTruthAfterAPush)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
