#include "robot/sim/scene_json.h"

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "robot/sim/world.h"
#include "sim_fixtures.h"

namespace affmap::robot::sim {
namespace {

using nlohmann::json;
using testing::message_of;

json table() {
  return json::parse(R"({"name": "table", "fixed": true, "position": [0.6, 0, 0], "parts": [
      {"shape": "box", "size": [0.5, 1.0, 0.7], "position": [0, 0, 0.35], "colour": [180, 150, 110]}]})");
}

json cube(const std::string& name, double x) {
  json c = json::parse(R"({"position": [0.5, 0, 0.7], "parts": [
      {"shape": "box", "size": [0.04, 0.04, 0.04], "position": [0, 0, 0.02], "colour": [200, 160, 110]}]})");
  c["name"] = name;
  c["position"][0] = x;
  return c;
}

json scene_with(const json& extra) {
  return json{{"name", "test"}, {"objects", json::array({table(), extra})}};
}

TEST(SceneJson, TheKitchenHasThePapersObjects) {
  const Scene scene = testing::kitchen();
  EXPECT_EQ(scene.name, "kitchen");
  for (const char* name : {"table", "button_panel", "screen", "bowl_1", "bowl_2", "bowl_3", "mug_1",
                           "mug_2", "mug_3", "locomotive_1", "locomotive_2", "duplo_green",
                           "duplo_red", "duplo_purple", "duplo_orange", "duplo_yellow", "toy_car",
                           "wooden_cube_1", "wooden_cube_2"}) {
    EXPECT_GE(scene.find(name), 0) << name;
  }
  const auto& panel = scene.objects[scene.find("button_panel")];
  int caps = 0;
  for (const Part& part : panel.parts) caps += part.role == PartRole::cap;
  EXPECT_EQ(caps, 5);
  EXPECT_TRUE(panel.fixed);
  // A bowl is its floor and 12 slanted walls, so that bowls nest.
  const auto& bowl = scene.objects[scene.find("bowl_1")];
  EXPECT_EQ(bowl.parts.size(), 26u);  // the floor and 12 walls seen, a plate and 12 capsules the physics uses
  EXPECT_NEAR(bowl.world_box().sizes().x(), 2 * 0.078f, 0.004f);
  EXPECT_NEAR(bowl.world_box().sizes().z(), 0.055f, 0.003f);
  EXPECT_DOUBLE_EQ(bowl.material.mass, 0.28);
  EXPECT_DOUBLE_EQ(scene.objects[scene.find("wooden_cube_1")].material.density, 600.0);
  EXPECT_DOUBLE_EQ(scene.objects[scene.find("wooden_cube_1")].material.friction, 0.5);
  EXPECT_FALSE(scene.objects[scene.find("duplo_red")].parts[1].collides);  // a stud
  EXPECT_EQ(scene.objects[scene.find("bowl_3")].support, scene.find("bowl_2"));
  EXPECT_TRUE(scene.rests_on(scene.find("mug_3"), scene.find("mug_1")));
  EXPECT_EQ(scene.objects[scene.find("wooden_cube_1")].support, scene.find("table"));
  EXPECT_EQ(scene.reset_policy, ResetPolicy::random_free);
  EXPECT_DOUBLE_EQ(scene.screen.active_seconds, 5.0);
}

TEST(SceneObject, RoundAboutTheVerticalIsWhatATurnInPlaceLeavesLookingTheSame) {
  const Scene scene = testing::kitchen();
  const auto round = [&](const char* name) { return scene.objects[scene.find(name)].round_about_vertical(); };
  EXPECT_TRUE(round("bowl_1"));  // twelve walls alike around a round floor
  EXPECT_TRUE(round("bowl_3"));
  EXPECT_FALSE(round("mug_1"));  // its handle
  EXPECT_FALSE(round("wooden_cube_1"));
  EXPECT_FALSE(round("duplo_red"));
  SceneObject can;
  can.parts.push_back(Part{});
  can.parts[0].shape = Shape::cylinder(0.03f, 0.1f);
  can.parts[0].pose = Eigen::Translation3f(0.0f, 0.0f, 0.05f) * Eigen::Isometry3f::Identity();
  EXPECT_TRUE(can.round_about_vertical());
  can.parts[0].pose = Eigen::Translation3f(0.02f, 0.0f, 0.05f) * Eigen::Isometry3f::Identity();  // off the axis
  EXPECT_FALSE(can.round_about_vertical());
  SceneObject lying = can;  // a cylinder on its side
  lying.parts[0].pose = Eigen::AngleAxisf(1.5708f, Eigen::Vector3f::UnitX()) * Eigen::Isometry3f::Identity();
  EXPECT_FALSE(lying.round_about_vertical());
  SceneObject ball;
  ball.parts.push_back(Part{});
  ball.parts[0].shape = Shape::sphere(0.04f);
  EXPECT_TRUE(ball.round_about_vertical());
}

TEST(SceneJson, TheSmallTabletopSceneHasOneButton) {
  const Scene scene = load_scene(scene_path("tabletop"));
  EXPECT_EQ(scene.objects.size(), 8u);
  int caps = 0;
  for (const Part& part : scene.objects[scene.find("button_panel")].parts) caps += part.role == PartRole::cap;
  EXPECT_EQ(caps, 1);
  EXPECT_EQ(scene.objects[scene.find("bowl_1")].support, scene.find("table"));
}

TEST(SceneJson, AnUnknownShapeIsNamed) {
  json c = cube("cube", 0.5);
  c["parts"][0]["shape"] = "cone";
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }),
            "object \"cube\": part 0: unknown shape \"cone\" (box, cylinder, sphere, capsule or bowl)");
}

TEST(SceneJson, AMissingFieldIsNamed) {
  json c = cube("cube", 0.5);
  c.erase("position");
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }),
            "object \"cube\": missing field \"position\"");
  c = cube("cube", 0.5);
  c["parts"][0].erase("colour");
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }),
            "object \"cube\": part 0: missing field \"colour\"");
  c = cube("cube", 0.5);
  c["parts"][0] = json{{"shape", "cylinder"}, {"radius", 0.02}, {"colour", {1, 2, 3}}};
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }),
            "object \"cube\": part 0: missing field \"height\"");
}

TEST(SceneJson, ANegativeSizeIsNamed) {
  json c = cube("cube", 0.5);
  c["parts"][0]["size"][1] = -0.04;
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }),
            "object \"cube\": part 0: \"size\" must be positive, got -0.04");
  c["parts"][0] = json{{"shape", "sphere"}, {"radius", -0.01}, {"colour", {1, 2, 3}}};
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }),
            "object \"cube\": part 0: \"radius\" must be positive, got -0.01");
}

TEST(SceneJson, OverlappingObjectsAreNamed) {
  json s = scene_with(cube("cube_a", 0.5));
  s["objects"].push_back(cube("cube_b", 0.52));
  EXPECT_EQ(message_of([&] { scene_from_json(s); }),
            "objects \"cube_a\" and \"cube_b\" overlap (part 0 of \"cube_a\" and part 0 of "
            "\"cube_b\"); move one of them or declare \"on\"");
  s["objects"][2]["position"][0] = 0.545;  // 5 mm apart: fine
  EXPECT_NO_THROW(scene_from_json(s));
}

TEST(SceneJson, OtherMistakesAreNamed) {
  json c = cube("cube", 0.5);
  c["colour"] = {1, 2, 3};
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }), "object \"cube\": unknown key \"colour\"");
  c = cube("cube", 0.5);
  c["position"][2] = 0.9;
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }),
            "object \"cube\": \"position\" z = 0.9 rests on nothing; put it on a surface or declare \"on\"");
  c = cube("cube", 0.5);
  c["on"] = "shelf";
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }),
            "object \"cube\": \"on\" names no other object: \"shelf\"");
  c = cube("cube", 0.5);
  c["parts"][0]["role"] = "knob";
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }),
            "object \"cube\": part 0: \"role\" must be one of body, cap, status, got \"knob\"");
  c = cube("cube", 0.5);
  c["parts"][0]["colour"] = {300, 0, 0};
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }),
            "object \"cube\": part 0: \"colour\" values must be in [0, 255], got 300");
  c = cube("cube", 0.5);
  c["fixed"] = true;
  c["mass"] = 0.1;
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }),
            "object \"cube\": a fixed object has no \"mass\" or \"density\": it never moves");
  c = cube("cube", 0.5);
  c["pushable"] = true;
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }).rfind(
                "object \"cube\": \"pushable\" is not a scene field: what an object affords is what the physics does", 0),
            0u);
  c = cube("cube", 0.5);
  c["friction"] = 0;
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }), "object \"cube\": \"friction\" must be in (0, 2], got 0");
  c = cube("cube", 0.5);
  c["restitution"] = 1.5;
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }),
            "object \"cube\": \"restitution\" must be in [0, 0.9], got 1.5");
  c = cube("cube", 0.5);
  c["parts"][0]["role"] = "cap";
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }),
            "object \"cube\": part 0: a \"cap\" part belongs to a fixed object (a panel, a screen)");
  c = cube("cube", 0.5);
  c["parts"][0]["collides"] = false;
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }),
            "object \"cube\": at least one part must collide (\"collides\": true)");
  c = cube("cube", 0.5);
  c["parts"][0] = json::parse(R"({"shape": "bowl", "radius": 0.05, "height": 0.04, "base_radius": 0.06, "colour": [1, 2, 3]})");
  EXPECT_EQ(message_of([&] { scene_from_json(scene_with(c)); }),
            "object \"cube\": part 0: \"base_radius\" must be above \"wall\" and at most \"radius\", got 0.06");
  json s = scene_with(cube("table", 0.5));
  EXPECT_EQ(message_of([&] { scene_from_json(s); }), "object \"table\": \"name\" is used twice");
}

TEST(SceneJson, APhysicallyImpossibleSceneIsRefusedWhenItsWorldIsBuilt) {
  // Parsed as a file, simulated as a world: two cubes in one another are
  // refused by the physics, and so is a cube floating in the air.
  json a = cube("a", 0.5), b = cube("b", 0.52);
  b["on"] = "a";  // the file's overlap check lets a declared pile pass
  EXPECT_EQ(message_of([&] { World(scene_from_json(json{{"name", "t"}, {"objects", {table(), a, b}}}), PhysicsOptions{}); }),
            "objects \"a\" and \"b\" interpenetrate by 10.0 mm; move one of them");
  json high = cube("high", 0.5);
  high["position"][2] = 0.74;
  high["on"] = "table";
  const std::string why = message_of([&] { World(scene_from_json(scene_with(high)), PhysicsOptions{}); });
  EXPECT_EQ(why.rfind("object \"high\" does not rest where the scene puts it: it moved 4.0 cm", 0), 0u) << why;
  // The kitchen is valid: it settles where its file puts it.
  EXPECT_NO_THROW(World(testing::kitchen(), PhysicsOptions{}));
}

TEST(SceneJson, FilesAreReadAndTheirErrorsNameThePath) {
  EXPECT_EQ(message_of([] { load_scene("/nonexistent/scene.json"); }),
            "cannot read scene file /nonexistent/scene.json");
  const auto dir = std::filesystem::temp_directory_path() / ("affmap_scene_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "bad.json").string();
  json c = cube("cube", 0.5);
  c["parts"][0]["shape"] = "cone";
  std::ofstream(path) << scene_with(c).dump();
  EXPECT_EQ(message_of([&] { load_scene(path); }),
            "scene file " + path + ": object \"cube\": part 0: unknown shape \"cone\" (box, cylinder, sphere, capsule or bowl)");
  std::ofstream(path) << "{\"objects\": [";
  EXPECT_NE(message_of([&] { load_scene(path); }).find("is not valid JSON"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace affmap::robot::sim
