#include "engine/explore/experiment_config.h"

#include <string>

#include <gtest/gtest.h>

#include "engine/core/error.h"

namespace affmap::engine::explore {
namespace {

std::string error_of(const std::string& text) {
  try {
    experiment_from_json(nlohmann::json::parse(text));
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ExperimentConfig, ThePresetsParseAndValidate) {
  for (const char* preset : {"push", "press", "lift", "whole-table/press"}) {
    const std::string path = std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments/" + preset + ".json";
    const ExperimentConfig c = load_experiment(path);
    const std::string name = std::string(preset).substr(std::string(preset).rfind('/') + 1);
    EXPECT_EQ(c.affordance.name, name);
    EXPECT_EQ(c.name, name);
    // Every default made explicit survives a round trip.
    EXPECT_EQ(to_json(experiment_from_json(to_json(c))), to_json(c));
  }
  // Over the whole table the bootstrap must end: caps are 1-2 % of it.
  EXPECT_GT(load_experiment(std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments/whole-table/press.json")
                .affordance.bootstrap.max_interactions,
            0);
}

TEST(ExperimentConfig, StoredNumbersAreTheOnesWritten) {
  // Float options are written with the digits of the preset (0.01), not the
  // float's binary expansion (0.009999999776482582), and read back the same.
  const ExperimentConfig c = load_experiment(std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments/push.json");
  const std::string text = to_json(c).dump();
  EXPECT_NE(text.find("\"distance\":0.01,"), std::string::npos) << text;
  EXPECT_EQ(text.find("99999"), std::string::npos) << text;
  EXPECT_EQ(text.find("00000"), std::string::npos) << text;
  EXPECT_EQ(to_json(experiment_from_json(nlohmann::json::parse(text))), to_json(c));
}

TEST(ExperimentConfig, MinimalConfigGetsDefaults) {
  const ExperimentConfig c = experiment_from_json(nlohmann::json::parse(R"({"affordance": {"name": "push"}})"));
  EXPECT_EQ(c.name, "push");
  EXPECT_EQ(c.iterations, 300);
  EXPECT_EQ(c.classifier.k_max, 4);
  EXPECT_EQ(c.classifier.seed, c.seed_for("classifier"));
  EXPECT_NE(c.seed_for("explorer"), c.seed_for("robot"));
  ExperimentConfig other = c;
  other.seed = 2;
  EXPECT_NE(other.seed_for("explorer"), c.seed_for("explorer"));
}

TEST(ExperimentConfig, ErrorsNameTheKeyPath) {
  EXPECT_EQ(error_of(R"({"iterations": 10})"), "affordance is missing");
  EXPECT_EQ(error_of(R"({"affordance": {"name": "push"}, "iteration": 10})"),
            "unknown key iteration (expected name, affordance, classifier, exploration, "
            "perception, detectors, iterations, metrics_every, seed, robot, requirements)");
  EXPECT_EQ(error_of(R"({"affordance": {"name": "push"}, "metrics_every": 0})"),
            "metrics_every must be in [1, 100000], got 0");
  EXPECT_EQ(error_of(R"({"affordance": {"name": "push"}, "metrics_every": "10"})"), "metrics_every must be an integer");
  EXPECT_EQ(error_of(R"({"affordance": {"name": "push"}, "metrics_every": 10})"), "(accepted)");
  EXPECT_EQ(error_of(R"({"affordance": {"name": "push"}, "classifier": {"alpha": 2}})"),
            "classifier: cmm option alpha must be in (0, 1), got 2");
  EXPECT_EQ(error_of(R"({"affordance": {"name": "push"}, "classifier": {"seed": 2}})"),
            "classifier.seed is not set here: the run's \"seed\" seeds every generator");
  EXPECT_EQ(error_of(R"({"affordance": {"name": "push", "detector": "x"}})"),
            "affordance: affordance option detector must be \"change\", \"screen\", \"gripper\" or \"operator\", got \"x\"");
  // The section's key first, so that a form can find the field.
  EXPECT_EQ(error_of(R"({"affordance": {"name": "push"}, "exploration": {"min_points": -1}})"),
            "exploration: exploration option min_points must be in [0, 100000], got -1");
  EXPECT_EQ(error_of(R"({"affordance": {"name": "push"}, "iterations": 0})"),
            "iterations must be in [1, 100000], got 0");
  EXPECT_EQ(error_of(R"({"affordance": {"name": "push"}, "seed": -3})"),
            "seed must be a non-negative integer");
  // Without a region the press detector locates the display itself.
  EXPECT_EQ(error_of(R"({"affordance": {"name": "press", "detector": "screen"}})"), "(accepted)");
  EXPECT_EQ(error_of(R"({"affordance": {"name": "press", "detector": "screen"},
                         "detectors": {"screen": {"region": "auto", "locate": {"min_area": 2}}}})"),
            "detectors.screen: screen detector option locate.min_area must be in [16, 100000], got 2");
  EXPECT_EQ(error_of(R"({"affordance": {"name": "push"}, "perception": {"supervoxels": {"seed_resolution": 5}}})")
                .rfind("perception.supervoxels: ", 0),
            0u);
}

TEST(ExperimentConfig, FileErrorsNameTheFile) {
  try {
    load_experiment("/nonexistent/push.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/push.json: cannot open the experiment config");
  }
}

}  // namespace
}  // namespace affmap::engine::explore
