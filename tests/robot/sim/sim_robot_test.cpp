#include "robot/sim/sim_robot.h"

#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>

#include <gtest/gtest.h>

#include "sim_fixtures.h"

namespace affmap::robot::sim {
namespace {

using testing::object;

/// The observed point at the pixel where a world point projects.
core::Point observed_at(const SimRobot& robot, const core::Observation& obs, const Eigen::Vector3f& world) {
  const auto pixel = robot.kinect().project(robot.world_from_camera().inverse(Eigen::Isometry) * world);
  if (!pixel) throw Error("not in view");
  return obs.cloud.points[static_cast<std::size_t>(pixel->y()) * obs.cloud.width + pixel->x()];
}

core::Cloud one_point(const core::Point& p) {
  core::Cloud cloud;
  cloud.width = 1;
  cloud.points = {p};
  return cloud;
}

TEST(SimRobot, ObservesAnOrganisedKinectFrameWithoutLabels) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  EXPECT_EQ(robot.name(), "sim");
  const core::Observation first = robot.observe();
  const core::Observation second = robot.observe();
  EXPECT_EQ(first.cloud.width, 512u);
  EXPECT_EQ(first.cloud.height, 424u);
  EXPECT_NO_THROW(first.cloud.validate());
  EXPECT_FALSE(first.cloud.has_labels());  // nothing but what a sensor gives
  ASSERT_TRUE(first.rgb.has_value());
  EXPECT_EQ(first.rgb->width, 512);
  EXPECT_GT(first.cloud.valid_count(), first.cloud.size() * 9 / 10);
  EXPECT_LT(first.cloud.valid_count(), first.cloud.size());  // dark wheels, screen frame
  EXPECT_GT(second.stamp, first.stamp);
  EXPECT_NE(first.cloud.points[100000].z, second.cloud.points[100000].z + 1.0f);
  std::size_t same = 0, valid = 0;
  for (std::size_t i = 0; i < first.cloud.size(); ++i) {
    if (!first.cloud.points[i].valid() || !second.cloud.points[i].valid()) continue;
    ++valid;
    same += first.cloud.points[i].z == second.cloud.points[i].z;
  }
  EXPECT_LT(same, valid * 7 / 10);  // fresh noise every frame
}

TEST(SimRobot, GroundTruthMarksWhatAffordsEachPrimitive) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  const core::Observation obs = robot.observe();
  const Eigen::Vector3f cube = object(robot, "wooden_cube_2").pose.translation() + Eigen::Vector3f(0, 0, 0.045f);
  const core::Point on_cube = observed_at(robot, obs, cube);
  const core::Point on_table = observed_at(robot, obs, {0.45f, -0.40f, 0.72f});
  const core::Point on_car = observed_at(robot, obs, object(robot, "toy_car").pose.translation() + Eigen::Vector3f(0.04f, 0, 0.043f));
  ASSERT_TRUE(on_cube.valid() && on_table.valid() && on_car.valid());
  core::Cloud three;
  three.width = 3;
  three.points = {on_cube, on_table, on_car};
  EXPECT_EQ(robot.ground_truth("push", three), (std::vector<std::uint8_t>{1, 0, 1}));
  // The car is 7 cm across its body: the gripper holds it too.
  EXPECT_EQ(robot.ground_truth("lift", three), (std::vector<std::uint8_t>{1, 0, 1}));
  EXPECT_EQ(robot.ground_truth("press", three), (std::vector<std::uint8_t>{0, 0, 0}));
  EXPECT_EQ(robot.ground_truth("push", one_point(core::Point{})), std::vector<std::uint8_t>{0});
  const Scene& scene = robot.scene();
  EXPECT_EQ(robot.object_labels(three),
            (std::vector<int>{scene.find("wooden_cube_2"), scene.find("table"), scene.find("toy_car")}));

  const std::vector<std::uint8_t> press = robot.ground_truth("press", obs.cloud);
  const std::vector<std::uint8_t> push = robot.ground_truth("push", obs.cloud);
  ASSERT_EQ(press.size(), obs.cloud.size());
  std::size_t caps = 0, pushable = 0;
  for (std::size_t i = 0; i < press.size(); ++i) caps += press[i], pushable += push[i];
  EXPECT_GT(caps, 100u);     // five caps of ~4 cm at ~1 m: ~20 × 20 pixels each, partly seen
  EXPECT_LT(caps, 2500u);
  EXPECT_GT(pushable, 5000u);
  EXPECT_EQ(testing::message_of([&] { robot.ground_truth("grasp", three); }),
            "ground truth: affordance must be \"push\", \"press\" or \"lift\", got \"grasp\"");
}

TEST(SimRobot, GroundTruthFollowsTheObjectsWhenTheyMove) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  const Eigen::Vector3f start = object(robot, "wooden_cube_2").pose.translation();
  const core::Point before = observed_at(robot, robot.observe(), start + Eigen::Vector3f(0, 0, 0.045f));
  robot.execute(testing::action_at(robot, core::Primitive::push, start + Eigen::Vector3f(-0.023f, 0, 0.022f),
                                   -Eigen::Vector3f::UnitX()));
  EXPECT_EQ(robot.ground_truth("push", one_point(before)), std::vector<std::uint8_t>{0});
}

/// Observed points on the movable objects (camera frame), every `stride`th,
/// with a normal facing the camera.
struct Targets {
  std::vector<Eigen::Vector3f> points, normals;
};

Targets targets_on_movable_objects(const SimRobot& robot, const core::Observation& obs, std::size_t stride) {
  const std::vector<int> labels = robot.object_labels(obs.cloud);
  Targets t;
  std::size_t seen = 0;
  for (std::size_t i = 0; i < obs.cloud.size(); ++i) {
    const core::Point& p = obs.cloud.points[i];
    if (labels[i] < 0 || robot.scene().objects[static_cast<std::size_t>(labels[i])].fixed) continue;
    if (seen++ % stride != 0) continue;
    const Eigen::Vector3f at(p.x, p.y, p.z);
    t.points.push_back(at);
    t.normals.push_back(-at.normalized());
  }
  return t;
}

TEST(SimRobot, TheTruthAtATargetIsWhatThePrimitiveAimedThereDoes) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  const core::Observation obs = robot.observe();
  const Targets t = targets_on_movable_objects(robot, obs, 601);
  ASSERT_GT(t.points.size(), 20u);
  for (const char* affordance : {"push", "lift"}) {
    SCOPED_TRACE(affordance);
    const std::vector<std::uint8_t> truth = robot.target_truth(affordance, t.points, t.normals);
    ASSERT_EQ(truth.size(), t.points.size());
    const core::Primitive primitive = std::string(affordance) == "push" ? core::Primitive::push : core::Primitive::lift;
    std::size_t yes = 0;
    for (std::size_t k = 0; k < truth.size(); ++k) {
      yes += truth[k];
      EXPECT_EQ(truth[k] != 0, robot.truth_at(primitive, t.points[k], t.normals[k]).value_or(false)) << "target " << k;
    }
    EXPECT_GT(yes, 0u);  // both answers are met
    EXPECT_LT(yes, truth.size());
  }
  // Remembered: asked again, nothing is simulated.
  const std::size_t rollouts = robot.truth_rollouts();
  robot.target_truth("lift", t.points, t.normals);
  robot.target_truth("push", t.points, t.normals);
  EXPECT_EQ(robot.truth_rollouts(), rollouts);
  // Off every object, and on the panel's caps as the grouped truth says.
  const core::Point on_table = observed_at(robot, obs, {0.45f, -0.40f, 0.72f});
  const std::vector<Eigen::Vector3f> table{{on_table.x, on_table.y, on_table.z}}, up{{0, -1, 0}};
  EXPECT_EQ(robot.target_truth("lift", table, up), std::vector<std::uint8_t>{0});
  EXPECT_EQ(robot.target_truth("push", table, up), std::vector<std::uint8_t>{0});
  EXPECT_EQ(robot.target_truth("press", t.points, t.normals), std::vector<std::uint8_t>(t.points.size(), 0));
  EXPECT_EQ(testing::message_of([&] { robot.target_truth("lift", t.points, up); }),
            "target truth: " + std::to_string(t.points.size()) + " targets but 1 normals");
  EXPECT_EQ(testing::message_of([&] { robot.target_truth("grasp", table, up); }),
            "ground truth: affordance must be \"push\", \"press\" or \"lift\", got \"grasp\"");
}

TEST(SimRobot, APacedRobotStreamsTheMotionWithoutChangingWhatItObserves) {
  SimOptions fast;
  EXPECT_FALSE(SimRobot(testing::kitchen(), fast).streams_views());
  SimOptions paced;
  paced.pacing = 0.3;
  SimRobot robot(testing::kitchen(), paced);
  SimRobot unpaced(testing::kitchen(), fast);
  ASSERT_TRUE(robot.streams_views());
  EXPECT_FALSE(robot.next_view(0, 0.01)) << "nothing shown before the robot moves";
  const Eigen::Vector3f start = object(robot, "wooden_cube_2").pose.translation();
  const core::Action push = testing::action_at(robot, core::Primitive::push, start + Eigen::Vector3f(-0.023f, 0, 0.022f),
                                               -Eigen::Vector3f::UnitX());
  robot.observe();
  unpaced.observe();
  // A live map's thread takes the newest view while the robot pushes.
  std::vector<std::uint64_t> sequences;
  std::vector<float> depths;  // where the cube was seen, view by view
  std::atomic<bool> done{false};
  const auto pixel = robot.kinect().project(robot.world_from_camera().inverse(Eigen::Isometry) *
                                            (start + Eigen::Vector3f(-0.021f, 0, 0.02f)));
  ASSERT_TRUE(pixel);
  std::thread live([&] {
    std::uint64_t last = 0;
    while (!done) {
      const std::optional<Robot::View> view = robot.next_view(last, 0.05);
      if (!view) continue;
      EXPECT_GT(view->sequence, last);
      last = view->sequence;
      sequences.push_back(last);
      EXPECT_FALSE(view->observation.cloud.has_labels());
      depths.push_back(view->observation.cloud.points[static_cast<std::size_t>(pixel->y()) * 512 + pixel->x()].z);
    }
  });
  const auto began = std::chrono::steady_clock::now();
  const core::Outcome outcome = robot.execute(push);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  done = true;
  live.join();
  EXPECT_GE(took, 0.3 * outcome.duration * 0.9) << "paced: the motion's time";
  // How many views the live thread gets depends on how busy the machine
  // is (a timing, not a behaviour): more than one is what streaming means.
  EXPECT_GE(sequences.size(), 2u) << "views through the motion";
  // The cube was pushed away from the camera's pixel on its front face.
  ASSERT_GE(depths.size(), 2u);
  EXPECT_NE(depths.front(), depths.back());
  // What the run gets is the unpaced robot's, bit for bit.
  const core::Outcome same = unpaced.execute(push);
  EXPECT_EQ(outcome.status, same.status);
  EXPECT_EQ(outcome.duration, same.duration);
  const core::Observation a = robot.observe(), b = unpaced.observe();
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.cloud.size(); ++i) {
    const core::Point &p = a.cloud.points[i], &q = b.cloud.points[i];
    const bool equal = (std::memcmp(&p.x, &q.x, 3 * sizeof(float)) == 0) && p.r == q.r && p.g == q.g && p.b == q.b;
    differ += equal ? 0 : 1;
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(robot.state(), unpaced.state());
  // A wait shows the scene too.
  const std::uint64_t before_wait = sequences.back();
  robot.wait(0.1);
  const std::optional<Robot::View> after_wait = robot.next_view(before_wait, 0.0);
  ASSERT_TRUE(after_wait);
  EXPECT_GT(after_wait->sequence, before_wait);
}

TEST(SimRobot, IsMadeFromASceneNameOrPath) {
  const auto by_name = make_sim_robot("kitchen");
  EXPECT_GE(by_name->scene().find("button_panel"), 0);
  const auto by_path = make_sim_robot(std::string(AFFMAP_SOURCE_DIR) + "/configs/scenes/kitchen.json");
  EXPECT_EQ(by_path->scene().objects.size(), by_name->scene().objects.size());
  EXPECT_EQ(testing::message_of([] { make_sim_robot("attic"); }),
            "cannot read scene file " + std::string(AFFMAP_SOURCE_DIR) + "/configs/scenes/attic.json");
}

TEST(SimRobot, BadActionsAreRejected) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  core::Action action;
  action.target = Eigen::Vector3f(NAN, 0, 1);
  EXPECT_EQ(testing::message_of([&] { robot.execute(action); }),
            "sim: the action's target and normal must be finite");
  SimOptions bad;
  bad.frame_period = 0;
  EXPECT_EQ(testing::message_of([&] { SimRobot r(testing::kitchen(), bad); }),
            "sim option frame_period must be in (0, 10], got 0");
}

}  // namespace
}  // namespace affmap::robot::sim
