#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sim_fixtures.h"

namespace affmap::robot::sim {
namespace {

using core::Primitive;
using testing::action_at;

/// The i-th action of a fixed little exploration.
core::Action step(const SimRobot& robot, int i) {
  const auto& objects = robot.scene().objects;
  const char* names[] = {"wooden_cube_2", "bowl_3", "duplo_green", "mug_2", "locomotive_1"};
  const Eigen::Vector3f base = objects[robot.scene().find(names[i % 5])].world_box().center();
  const Primitive primitive = i % 3 == 2 ? Primitive::lift : Primitive::push;
  return action_at(robot, primitive, base + Eigen::Vector3f(-0.02f, 0.0f, 0.01f),
                   primitive == Primitive::lift ? Eigen::Vector3f(Eigen::Vector3f::UnitZ())
                                                : Eigen::Vector3f(-Eigen::Vector3f::UnitX()));
}

TEST(SimState, AResumedRobotContinuesExactlyAsTheUninterruptedOne) {
  SimOptions options;
  options.seed = 21;
  SimRobot straight(testing::kitchen(), options);
  for (int i = 0; i < 3; ++i) {
    straight.observe();
    straight.execute(step(straight, i));
  }
  // A press, a wait for the screen, and the press truth asked: the clock
  // and the truth's answers go into the state too.
  const SceneObject& panel = testing::object(straight, "button_panel");
  for (std::size_t p = 0; p < panel.parts.size(); ++p) {
    if (panel.parts[p].role != PartRole::cap) continue;
    const Eigen::AlignedBox3f cap = panel.part_world_box(p);
    straight.execute(action_at(straight, Primitive::press, {cap.min().x(), cap.center().y(), cap.center().z()},
                               -Eigen::Vector3f::UnitX()));
  }
  ASSERT_TRUE(straight.wait(2.5));
  const core::Observation seen = straight.observe();
  const std::vector<std::uint8_t> pressable = straight.ground_truth("press", seen.cloud);
  // Through the robot port, as the run does, and through text, as the store does.
  const Robot& port = straight;
  const nlohmann::json saved = nlohmann::json::parse(port.state().dump());
  SimRobot resumed(testing::kitchen(), options);
  static_cast<Robot&>(resumed).restore_state(saved);
  EXPECT_DOUBLE_EQ(resumed.time(), straight.time());
  EXPECT_EQ(resumed.ground_truth("press", seen.cloud), pressable);
  std::size_t moves = 0;
  for (int i = 3; i < 6; ++i) {
    const core::Outcome a = straight.execute(step(straight, i));
    const core::Outcome b = resumed.execute(step(resumed, i));
    EXPECT_EQ(a.gripper_opening, b.gripper_opening);
    EXPECT_EQ(straight.last_effect().moved, resumed.last_effect().moved);
    moves += straight.last_effect().moved.size();
  }
  EXPECT_GE(moves, 2u);  // the continuation does move things
  for (std::size_t i = 0; i < straight.scene().objects.size(); ++i) {
    EXPECT_EQ(straight.scene().objects[i].pose.matrix(), resumed.scene().objects[i].pose.matrix())
        << straight.scene().objects[i].name;
  }
  const core::Observation x = straight.observe(), y = resumed.observe();
  EXPECT_EQ(x.rgb->rgb, y.rgb->rgb);
  std::size_t same = 0;
  for (std::size_t i = 0; i < x.cloud.size(); ++i) {
    same += x.cloud.points[i].valid() == y.cloud.points[i].valid() &&
            (!x.cloud.points[i].valid() || x.cloud.points[i].z == y.cloud.points[i].z);
  }
  EXPECT_EQ(same, x.cloud.size());
  EXPECT_EQ(x.stamp, y.stamp);
}

TEST(SimState, AStateOfAnotherSceneIsRejected) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  nlohmann::json state = robot.state();
  state["objects"][3] = "fridge";
  EXPECT_EQ(testing::message_of([&] { robot.restore_state(state); }),
            "sim state: object 3 must be \"screen\", got \"fridge\"");
  state = robot.state();
  state["objects"].erase(0);
  EXPECT_EQ(testing::message_of([&] { robot.restore_state(state); }),
            "sim state: \"objects\" must list the scene's 20 objects");
  state = robot.state();
  state.erase("rng");
  EXPECT_EQ(testing::message_of([&] { robot.restore_state(state); }), "sim state: missing field \"rng\"");
  state = robot.state();
  state["physics"]["qpos"].erase(0);
  EXPECT_EQ(testing::message_of([&] { robot.restore_state(state); }).rfind("sim state: physics \"qpos\" must hold ", 0), 0u);
  EXPECT_TRUE(robot.state()["screen_active_until"].is_null());
}

}  // namespace
}  // namespace affmap::robot::sim
