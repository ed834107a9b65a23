#include "engine/explore/affordance_spec.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/explore/exploration_options.h"

namespace affmap::engine::explore {
namespace {

std::string error_of(const nlohmann::json& j) {
  try {
    affordance_from_json(j);
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(AffordanceSpec, ParsesAndRoundTrips) {
  const auto j = nlohmann::json::parse(R"({"name": "lift", "primitive": "lift",
      "detector": "gripper", "requires": ["push"], "colour": "#3CB44B",
      "bootstrap": {"min_per_class": 10, "choice": "required"}})");
  const AffordanceSpec s = affordance_from_json(j);
  EXPECT_EQ(s.name, "lift");
  EXPECT_EQ(s.primitive, core::Primitive::lift);
  EXPECT_EQ(s.detector, DetectorKind::gripper);
  EXPECT_EQ(s.requires_, std::vector<std::string>{"push"});
  EXPECT_EQ(s.colour.g, 0xb4);
  EXPECT_EQ(s.bootstrap.min_per_class, 10);
  EXPECT_EQ(s.bootstrap.choice, BootstrapChoice::required);
  EXPECT_EQ(to_json(affordance_from_json(to_json(s))), to_json(s));
  EXPECT_EQ(to_json(s)["colour"], "#3cb44b");
}

TEST(AffordanceSpec, ErrorsNameTheKey) {
  EXPECT_EQ(error_of({{"primitive", "push"}}), "affordance option name is missing");
  EXPECT_EQ(error_of({{"name", "push"}, {"primitve", "push"}}),
            "unknown affordance option \"primitve\" (expected name, primitive, detector, requires, "
            "colour, bootstrap)");
  EXPECT_EQ(error_of({{"name", "push"}, {"primitive", "kick"}}),
            "affordance option primitive must be \"push\", \"press\" or \"lift\", got \"kick\"");
  EXPECT_EQ(error_of({{"name", "push"}, {"detector", "magic"}}),
            "affordance option detector must be \"change\", \"screen\", \"gripper\" or \"operator\", got "
            "\"magic\"");
  EXPECT_EQ(error_of({{"name", "Push!"}}),
            "affordance option name must be 1-32 characters among a-z, 0-9, '_' and '-', got \"Push!\"");
  EXPECT_EQ(error_of({{"name", "push"}, {"colour", "red"}}),
            "affordance option colour \"red\" must be \"#rrggbb\" (6 hex digits)");
  EXPECT_EQ(error_of({{"name", "push"}, {"bootstrap", {{"min_per_class", -1}}}}),
            "affordance option bootstrap.min_per_class must be in [0, 1000], got -1");
  EXPECT_EQ(error_of({{"name", "push"}, {"bootstrap", {{"max_interactions", -5}}}}),
            "affordance option bootstrap.max_interactions must be in [0, 100000], got -5");
  EXPECT_EQ(affordance_from_json({{"name", "press"}, {"bootstrap", {{"max_interactions", 60}}}}).bootstrap.max_interactions,
            60);
  EXPECT_EQ(error_of({{"name", "push"}, {"requires", {"push"}}}),
            "affordance push cannot require itself");
  EXPECT_EQ(error_of({{"name", "push"}, {"requires", "lift"}}), "affordance option requires must be an array of names");
  EXPECT_EQ(error_of({{"name", "push"}, {"requires", {3}}}), "affordance option requires must be an array of names");
  EXPECT_EQ(error_of({{"name", 3}}), "affordance option name must be a string");
  EXPECT_EQ(error_of({{"name", "push"}, {"bootstrap", {{"choice", "greedy"}}}}),
            "affordance option bootstrap.choice must be \"uniform\" or \"required\", got \"greedy\"");
  EXPECT_EQ(error_of({{"name", "push"}, {"bootstrap", {{"every", 1}}}}),
            "unknown affordance option \"bootstrap.every\" (expected min_per_class, choice, max_interactions)");
  EXPECT_EQ(error_of({{"name", "push"}, {"bootstrap", {{"choice", "required"}}}}),
            "affordance option bootstrap.choice \"required\" needs requires");
}

TEST(ExplorationOptions, ParsesAndRejects) {
  EXPECT_EQ(exploration_from_json({{"strategy", "random"}}).strategy, Strategy::random);
  EXPECT_THROW(exploration_from_json({{"strategy", "greedy"}}), Error);
  try {
    exploration_from_json({{"max_unreachable_per_scene", 0}});
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "exploration option max_unreachable_per_scene must be in [1, 10000], got 0");
  }
  const auto message = [](const char* text) {
    try {
      exploration_from_json(nlohmann::json::parse(text));
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message(R"({"strategy": "greedy"})"), "exploration option strategy must be \"cmm\" or \"random\", got \"greedy\"");
  EXPECT_EQ(message(R"({"strategy": 1})"), "exploration option strategy must be a string");
  EXPECT_EQ(message(R"({"max_unreachable_per_scene": 2.5})"), "exploration option max_unreachable_per_scene must be an integer");
  EXPECT_EQ(message(R"({"coverage": 3})"), "exploration option coverage must be a JSON object");
  EXPECT_EQ(message(R"({"coverage": {"floor": 11}})"), "exploration option coverage.floor must be in [0, 10], got 11");
  EXPECT_EQ(message(R"({"reach": 1})"),
            "unknown exploration option \"reach\" (expected strategy, max_unreachable_per_scene, max_thickness, "
            "min_points, min_facing, density, novelty, coverage)");
  EXPECT_EQ(message(R"([1])"), "exploration options must be a JSON object");
}

}  // namespace
}  // namespace affmap::engine::explore
