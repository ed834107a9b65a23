// The models a new run requires (server/live/requirements.h): from a run of
// the server or a model state, refused with the field that names them.

#include "server/live/requirements.h"

#include <gtest/gtest.h>

#include "server/live/command_error.h"

namespace affmap::server::live {
namespace {

/// Runs 1 (push, with a model), 2 (push, no iteration yet), 3 (press).
RequirementSources sources(const std::map<std::string, nlohmann::json>& presets) {
  RequirementSources s;
  s.run = [](std::int64_t run) -> std::optional<RequirementSources::RunFacts> {
    if (run == 1 || run == 2) return RequirementSources::RunFacts{"push", "#e6194b"};
    if (run == 3) return RequirementSources::RunFacts{"press", "#4363d8"};
    return std::nullopt;
  };
  s.model = [](std::int64_t run) -> std::optional<engine::cmm::Model> {
    if (run == 1) return engine::cmm::Model(3);
    return std::nullopt;
  };
  s.presets = &presets;
  return s;
}

/// The field and message of the refusal of `given`, for a run requiring push.
std::pair<std::string, std::string> refusal(const std::map<std::string, RequirementRef>& given) {
  const std::map<std::string, nlohmann::json> presets;
  try {
    resolve_requirements(given, {"push"}, sources(presets));
  } catch (const CommandError& e) {
    return {e.detail().at("field"), e.detail().at("message")};
  }
  return {"accepted", ""};
}

RequirementRef of_run(std::int64_t run) { return RequirementRef{run, nullptr}; }

TEST(Requirements, ARunOfTheRightAffordanceGivesItsLastModelAndColour) {
  const std::map<std::string, nlohmann::json> presets;
  const auto models = resolve_requirements({{"push", of_run(1)}}, {"push"}, sources(presets));
  ASSERT_EQ(models.size(), 1u);
  EXPECT_EQ(models[0].requirement.name, "push");
  EXPECT_EQ(models[0].requirement.model.dimension(), 3u);
  EXPECT_EQ(models[0].colour, "#e6194b");
  EXPECT_TRUE(resolve_requirements({{"push", of_run(1)}}, {}, sources(presets)).empty());
}

TEST(Requirements, AModelStateIsReadAndColouredAsItsPreset) {
  const std::map<std::string, nlohmann::json> presets{
      {"push", {{"affordance", {{"name", "push"}, {"colour", "#123456"}}}}},
      {"press", {{"affordance", {{"name", "press"}, {"colour", "#654321"}}}}}};
  RequirementRef ref;
  ref.model = engine::cmm::Model(4).to_json();
  const auto models = resolve_requirements({{"push", ref}}, {"push"}, sources(presets));
  ASSERT_EQ(models.size(), 1u);
  EXPECT_EQ(models[0].requirement.model.dimension(), 4u);
  EXPECT_EQ(models[0].colour, "#123456");
}

TEST(Requirements, EachRefusalNamesTheField) {
  auto [field, message] = refusal({});
  EXPECT_EQ(field, "config.requirements.push");
  EXPECT_NE(message.find("{\"run\": ID}"), std::string::npos) << message;
  std::tie(field, message) = refusal({{"push", of_run(9)}});
  EXPECT_EQ(field, "config.requirements.push.run");
  EXPECT_EQ(message, "no run 9");
  std::tie(field, message) = refusal({{"push", of_run(3)}});
  EXPECT_EQ(field, "config.requirements.push.run");
  EXPECT_EQ(message, "run 3 explores press, not push");
  std::tie(field, message) = refusal({{"push", of_run(2)}});
  EXPECT_EQ(field, "config.requirements.push.run");
  EXPECT_EQ(message, "run 2 has no iteration yet");
  RequirementRef bad;
  bad.model = {{"not", "a model"}};
  std::tie(field, message) = refusal({{"push", bad}});
  EXPECT_EQ(field, "config.requirements.push.model");
  EXPECT_FALSE(message.empty());
}

}  // namespace
}  // namespace affmap::server::live
