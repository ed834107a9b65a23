// The runs a server knows (server/live/run_registry.h), loaded from a real
// store, and the presets it offers (server/live/presets.h).

#include "server/live/run_registry.h"

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "db/store.h"
#include "server/live/command_error.h"
#include "server/live/presets.h"
#include "tests/db/synthetic_run.h"
#include "tests/support/temp_dir.h"

namespace affmap::server::live {
namespace {

const std::string kPresets = std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments";

db::RunId new_run(db::Store& store, const std::string& name) {
  db::NewRun run;
  run.name = name;
  run.code_version = "test";
  return store.create_run(run, "test");
}

nlohmann::json id_only(const RunEntry& e) { return {{"id", e.info.id}}; }

TEST(RunRegistry, ItHoldsEveryStoredRunWithItsLastIterationsMetricsAndItsLastEvent) {
  testing::TempDir dir;
  auto store = db::Store::open(dir.file("runs.db"));
  const db::RunId ran = new_run(*store, "ran");
  store->begin_run(ran, "test");
  db::testing::SyntheticRun run(3);
  db::IterationRecord last;
  for (int i = 0; i < 4; ++i) {
    last = run.step();
    store->append_iteration(ran, last, run.model());
  }
  store->add_event(ran, {"operator", "command", {{"command", "note"}}, std::nullopt});
  const db::RunId created = new_run(*store, "created");

  RunRegistry registry;
  registry.load(*store);
  ASSERT_EQ(registry.size(), 2u);
  const RunEntry& r = registry.at(ran);
  EXPECT_EQ(r.info.name, "ran");
  EXPECT_EQ(r.info.iteration_count, 4);
  ASSERT_TRUE(r.metrics.count("positives"));
  EXPECT_EQ(r.metrics.at("positives"), last.metrics.at(0).value);  // the fourth iteration's, not an earlier one
  ASSERT_TRUE(r.metrics.count("undefined"));
  EXPECT_FALSE(r.metrics.at("undefined").has_value());  // recorded without a value
  EXPECT_EQ(r.last_event, store->events(ran).back().id);
  EXPECT_TRUE(registry.at(created).metrics.empty());
  EXPECT_EQ(registry.at(created).last_event, store->events(created).back().id);  // its "created" event

  EXPECT_EQ(registry.find(99), nullptr);
  try {
    registry.at(99);
    ADD_FAILURE() << "an unknown run was found";
  } catch (const CommandError& e) {
    EXPECT_EQ(e.kind(), CommandError::Kind::not_found);
    EXPECT_EQ(e.detail(), "no run 99");
  }
}

TEST(RunRegistry, TheListingIsNewestFirstAndKeptUntilARunChanges) {
  RunRegistry registry;
  for (std::int64_t id : {3, 1, 2}) {
    auto e = std::make_unique<RunEntry>();
    e->info.id = id;
    registry.add(id, std::move(e));
  }
  int summarised = 0;
  auto summarise = [&](const RunEntry& e) {
    ++summarised;
    return id_only(e);
  };
  std::vector<nlohmann::json> ids = registry.summaries(summarise);
  ASSERT_EQ(ids.size(), 3u);
  EXPECT_EQ(ids[0]["id"], 3);
  EXPECT_EQ(ids[2]["id"], 1);

  summarised = 0;
  const auto first = registry.listing(summarise);
  EXPECT_EQ(nlohmann::json::parse(*first), nlohmann::json::parse(R"({"runs": [{"id": 3}, {"id": 2}, {"id": 1}]})"));
  EXPECT_EQ(summarised, 3);
  EXPECT_EQ(registry.listing(summarise), first);  // kept: nothing summarised again
  EXPECT_EQ(summarised, 3);

  registry.at(2).info.name = "renamed";
  registry.changed();
  EXPECT_NE(registry.listing(summarise), first);
  EXPECT_EQ(summarised, 6);

  registry.erase(3);
  EXPECT_EQ(nlohmann::json::parse(*registry.listing(summarise)),
            nlohmann::json::parse(R"({"runs": [{"id": 2}, {"id": 1}]})"));
  std::vector<std::int64_t> order;
  registry.for_each([&](std::int64_t id, const RunEntry&) { order.push_back(id); });
  EXPECT_EQ(order, (std::vector<std::int64_t>{1, 2}));
}

TEST(Presets, EveryPresetOfTheFolderIsListedWithItsDefaultsExplicit) {
  const Presets presets(kPresets);
  const nlohmann::json& listing = presets.listing().at("presets");
  std::vector<std::string> names;
  for (const auto& p : listing) names.push_back(p.at("name").get<std::string>() + ".json");
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));  // in the order of the files
  ASSERT_NE(std::find(names.begin(), names.end(), "lift.json"), names.end());
  const auto lift = std::find(names.begin(), names.end(), "lift.json") - names.begin();
  EXPECT_EQ(listing[lift].at("affordance"), "lift");
  EXPECT_EQ(listing[lift].at("requires"), nlohmann::json::array({"push"}));
  // Defaults the file leaves out are written out.
  EXPECT_TRUE(presets.config("lift").at("classifier").contains("covariance"));
  EXPECT_EQ(presets.config("lift"), listing[lift].at("config"));
  EXPECT_EQ(presets.configs().size(), names.size());
}

TEST(Presets, AnUnknownPresetIsAnInvalidFieldNamingThoseThereAre) {
  testing::TempDir dir;
  std::filesystem::copy_file(kPresets + "/push.json", dir.file("a.json"));
  std::filesystem::copy_file(kPresets + "/push.json", dir.file("b.json"));
  dir.write("README.txt", "not a preset");
  const Presets presets(dir.file(""));
  EXPECT_EQ(presets.configs().size(), 2u);  // only the .json files
  try {
    presets.config("c");
    ADD_FAILURE() << "an unknown preset was found";
  } catch (const CommandError& e) {
    EXPECT_EQ(e.kind(), CommandError::Kind::invalid_field);
    EXPECT_EQ(e.detail().at("field"), "preset");
    EXPECT_EQ(e.detail().at("message"), "no preset \"c\" (there are: a, b)");
  }
}

TEST(Presets, AFolderThatCannotBeReadOrABadPresetIsNamed) {
  testing::TempDir dir;
  try {
    const Presets none(dir.file("missing"));
    ADD_FAILURE() << "a missing folder was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot read the presets folder " + dir.file("missing")), std::string::npos)
        << e.what();
  }
  dir.write("bad.json", R"({"iterations": "many"})");
  try {
    const Presets bad(dir.file(""));
    ADD_FAILURE() << "a bad preset was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(Presets().listing().at("presets").empty());
}

}  // namespace
}  // namespace affmap::server::live
