// The screen locator (engine/perception/screen_locator.h) on simulator
// frames, end to end: locate the status display on the "before" image, press
// a button cap, read the display where it was found on the "after" image.
// Only the simulator's public API is used (make_sim_robot, observe, execute,
// and the ground truth to find a cap), so that the test outlives a rewrite
// of the simulator's insides; the moved-screen scenes edit the kitchen's
// scene file ("screen" object: position, yaw).

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/perception/screen_locator.h"
#include "robot/sim/sim_robot.h"

namespace affmap::robot::sim {
namespace {

namespace perception = engine::perception;

/// The kitchen with its screen put elsewhere, written to a temporary file.
std::string kitchen_with_screen_at(const std::string& name, const Eigen::Vector3f& position, double yaw) {
  std::ifstream in(std::string(AFFMAP_SOURCE_DIR) + "/configs/scenes/kitchen.json");
  nlohmann::json scene = nlohmann::json::parse(in);
  for (nlohmann::json& object : scene["objects"]) {
    if (object["name"] != "screen") continue;
    object["position"] = {position.x(), position.y(), position.z()};
    object["yaw"] = yaw;
  }
  scene["name"] = name;
  const std::filesystem::path path = std::filesystem::temp_directory_path() / ("affmap-screen-" + name + ".json");
  std::ofstream(path) << scene.dump();
  return path.string();
}

/// A press at the middle of one button cap's visible face, along its normal
/// (the points the ground truth says afford press, nearest the first one).
core::Action press_a_cap(const SimRobot& robot, const core::Cloud& cloud) {
  const std::vector<std::uint8_t> truth = robot.ground_truth("press", cloud);
  std::vector<Eigen::Vector3f> cap;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!truth[i]) continue;
    const Eigen::Vector3f p(cloud.points[i].x, cloud.points[i].y, cloud.points[i].z);
    if (cap.empty() || (p - cap.front()).norm() < 0.02f) cap.push_back(p);
  }
  EXPECT_GE(cap.size(), 20u) << "no button cap in view";
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  for (const auto& p : cap) mean += p / static_cast<float>(cap.size());
  Eigen::Matrix3f scatter = Eigen::Matrix3f::Zero();
  for (const auto& p : cap) scatter += (p - mean) * (p - mean).transpose();
  Eigen::Vector3f normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f>(scatter).eigenvectors().col(0);
  if (normal.dot(-mean) < 0) normal = -normal;  // towards the camera
  core::Action action;
  action.primitive = core::Primitive::press;
  action.target = mean;
  action.normal = normal;
  return action;
}

void print(const char* scene, const perception::ScreenLocation& where) {
  for (const perception::ScreenCandidate& c : where.candidates) {
    std::printf("[ measured ] %s: %s%s%s\n", scene, perception::describe(c).c_str(), c.rejected.empty() ? "" : ": ",
                c.rejected.c_str());
  }
}

/// Locates the display before, presses a cap, reads where it was found after.
void press_and_read(const std::string& scene, const char* label) {
  SCOPED_TRACE(label);
  const std::unique_ptr<SimRobot> robot = make_sim_robot(scene);
  const core::Observation before = robot->observe();
  ASSERT_TRUE(before.rgb);
  const perception::ScreenLocation where = perception::locate_screen(*before.rgb, perception::ScreenOptions{});
  print(label, where);
  ASSERT_TRUE(where.region) << where.why_not;
  EXPECT_EQ(where.colour, perception::ScreenState::red);
  EXPECT_GT(where.region->width * where.region->height, 1500);
  perception::ScreenOptions read;
  read.region = *where.region;
  EXPECT_EQ(perception::read_screen(*before.rgb, read).state, perception::ScreenState::red);
  ASSERT_EQ(robot->execute(press_a_cap(*robot, before.cloud)).status, core::OutcomeStatus::executed);
  const core::Observation after = robot->observe();
  EXPECT_EQ(perception::read_screen(*after.rgb, read).state, perception::ScreenState::green);
  // And the display is found green there too.
  const perception::ScreenLocation again = perception::locate_screen(*after.rgb, perception::ScreenOptions{});
  ASSERT_TRUE(again.region) << again.why_not;
  EXPECT_EQ(again.colour, perception::ScreenState::green);
  EXPECT_NEAR(again.region->x, where.region->x, 3);
  EXPECT_NEAR(again.region->y, where.region->y, 3);
}

TEST(ScreenLocatorOnTheSimulator, TheKitchensDisplayIsFoundAndTurnsGreenWhenACapIsPressed) {
  press_and_read("kitchen", "kitchen");
}

TEST(ScreenLocatorOnTheSimulator, AMovedDisplayIsFoundWhereTheKitchensRectangleSeesNothing) {
  const std::string moved = kitchen_with_screen_at("moved-left", {0.80f, 0.45f, 0.72f}, -25.0);
  const std::string behind = kitchen_with_screen_at("moved-behind", {0.92f, 0.16f, 0.72f}, 12.0);
  press_and_read(moved, "screen moved left and turned");
  press_and_read(behind, "screen moved behind");
  // The kitchen's configured rectangle no longer sees the display there.
  perception::ScreenOptions kitchen_region;
  kitchen_region.region = {115, 90, 55, 25};
  for (const std::string& scene : {moved, behind}) {
    const core::Observation frame = make_sim_robot(scene)->observe();
    EXPECT_EQ(perception::read_screen(*frame.rgb, kitchen_region).state, perception::ScreenState::unknown);
    std::filesystem::remove(scene);
  }
}

TEST(ScreenLocatorOnTheSimulator, TheTabletopsDisplayIsFound) { press_and_read("tabletop", "tabletop"); }

}  // namespace
}  // namespace affmap::robot::sim
