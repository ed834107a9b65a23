// The run manager (server/live/run_manager.h) in C++, without the network:
// runs created from the presets, driven by commands, heard by a hub that
// records what subscribers would see; the store read again by a new manager.

#include "server/live/run_manager.h"

#include <chrono>
#include <future>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "server/live/command_error.h"
#include "tests/server/live/manager_support.h"
#include "tests/support/temp_dir.h"

namespace affmap::server::live {
namespace {

using namespace std::chrono_literals;
using namespace manager_test;

TEST(RunManager, ARunFromAPresetRunsToItsEndAndTheHubHearsEveryIteration) {
  testing::TempDir dir;
  RecordingHub hub;
  RunManager manager(options(dir), hub);
  const nlohmann::json created = manager.create(push(3, true), "test");
  const std::int64_t id = created.at("id");
  EXPECT_EQ(created.at("affordance"), "push");
  EXPECT_EQ(created.at("iterations"), 3);
  // The run says finished before its worker has let go of its robot and
  // store: the worker is waited for too.
  const nlohmann::json done =
      wait_for(manager, id, [&](const auto& s) { return status_of(s) == "finished" && manager.live_count() == 0; });
  EXPECT_EQ(done.at("iteration"), 3);
  EXPECT_EQ(done.at("live"), false);
  EXPECT_EQ(done.at("resumable"), false);
  const int samples = done.at("samples").at("effect").get<int>() + done.at("samples").at("no_effect").get<int>();
  EXPECT_EQ(samples, 3);
  EXPECT_EQ(manager.live_count(), 0u);
  EXPECT_EQ(manager.run_count(), 1u);
  std::lock_guard<std::mutex> lock(hub.m);
  std::vector<std::int64_t> rows;
  for (const auto& r : hub.metric_rows) rows.push_back(r.at("iteration"));
  EXPECT_EQ(rows, (std::vector<std::int64_t>{1, 2, 3}));
  ASSERT_FALSE(hub.map_iterations.empty());
  EXPECT_EQ(hub.map_iterations.back(), std::make_pair(id, std::int64_t{3}));
  // Creation and the status changes go to every session; the last says finished.
  ASSERT_FALSE(hub.states.empty());
  EXPECT_EQ(hub.states.front().at("to_everyone"), true);
  nlohmann::json last_status;
  for (const auto& s : hub.states) {
    if (s.at("to_everyone")) last_status = s.at("summary");
  }
  EXPECT_EQ(status_of(last_status), "finished");
}

TEST(RunManager, PauseTakesEffectAfterAnIterationResumeGoesOnAndAStoppedRunIsResumable) {
  testing::TempDir dir;
  RecordingHub hub;
  RunManager manager(options(dir), hub);
  const std::int64_t id = manager.create(push(200, true), "test").at("id");
  wait_for(manager, id, [](const auto& s) { return s.at("iteration").template get<int>() >= 1; });
  const nlohmann::json pausing = manager.pause(id, "test", "a look");
  EXPECT_TRUE(pausing.at("pending") == "pause" || status_of(pausing) == "paused") << pausing.dump();
  const nlohmann::json paused = wait_for(manager, id, [](const auto& s) { return status_of(s) == "paused"; });
  EXPECT_EQ(paused.at("live"), true);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(manager.summary(id).at("iteration"), paused.at("iteration"));  // nothing runs while paused
  EXPECT_EQ(refusal([&] { manager.pause(id, "test", ""); }).first, CommandError::Kind::conflict);

  Answer resumed;
  manager.resume(id, "test", "", resumed.reply());
  EXPECT_EQ(status_of(resumed.get()), "running");
  const std::int64_t at = paused.at("iteration");
  wait_for(manager, id, [at](const auto& s) { return s.at("iteration").template get<std::int64_t>() > at; });

  manager.stop(id, "test", "enough");
  const nlohmann::json stopped = wait_for(manager, id, [](const auto& s) { return status_of(s) == "stopped"; });
  EXPECT_EQ(stopped.at("live"), false);
  EXPECT_EQ(stopped.at("resumable"), true);
  EXPECT_EQ(stopped.at("status_reason"), "enough");
  std::lock_guard<std::mutex> lock(hub.m);
  std::vector<std::string> commands;
  for (const auto& k : hub.event_kinds) {
    if (k == std::to_string(id) + ":command") commands.push_back(k);
  }
  EXPECT_GE(commands.size(), 3u);  // pause, resume, stop (and create, start)
}

TEST(RunManager, ABadRequestNamesItsFieldAndStoresNothing) {
  testing::TempDir dir;
  RecordingHub hub;
  RunManager manager(options(dir), hub);
  CreateRequest r = push(3, false);
  r.preset = "pull";
  auto [kind, detail] = refusal([&] { manager.create(r, "test"); });
  EXPECT_EQ(kind, CommandError::Kind::invalid_field);
  EXPECT_EQ(detail.at("field"), "preset");
  EXPECT_NE(detail.at("message").get<std::string>().find("push"), std::string::npos) << detail.dump();

  r = push(3, false);
  r.config["classifier"] = {{"alpha", 2}};
  std::tie(kind, detail) = refusal([&] { manager.create(r, "test"); });
  EXPECT_EQ(kind, CommandError::Kind::invalid_field);
  EXPECT_EQ(detail.at("field"), "config");
  EXPECT_NE(detail.at("message").get<std::string>().find("alpha"), std::string::npos) << detail.dump();

  // Lift needs push's model: none given, then a run that is not a push run.
  CreateRequest lift;
  lift.preset = "lift";
  std::tie(kind, detail) = refusal([&] { manager.create(lift, "test"); });
  EXPECT_EQ(detail.at("field"), "config.requirements.push");
  const std::int64_t press = [&] {
    CreateRequest p;
    p.preset = "press";
    return manager.create(p, "test").at("id").get<std::int64_t>();
  }();
  lift.requirements["push"].run = press;
  std::tie(kind, detail) = refusal([&] { manager.create(lift, "test"); });
  EXPECT_EQ(detail.at("field"), "config.requirements.push.run");
  EXPECT_NE(detail.at("message").get<std::string>().find("explores press"), std::string::npos) << detail.dump();
  EXPECT_EQ(manager.run_count(), 1u);  // the press run alone

  EXPECT_EQ(refusal([&] { manager.summary(99); }).first, CommandError::Kind::not_found);
  EXPECT_EQ(refusal([&] { manager.pause(press, "test", ""); }).first, CommandError::Kind::conflict);
}

TEST(RunManager, ANewManagerOnTheStoreSeesItsRunsAndRebuildsTheirMaps) {
  testing::TempDir dir;
  std::int64_t id = 0;
  {
    RecordingHub hub;
    RunManager manager(options(dir), hub);
    id = manager.create(push(2, true), "test").at("id");
    wait_for(manager, id, [](const auto& s) { return status_of(s) == "finished"; });
  }
  RecordingHub hub;
  RunManager again(options(dir), hub);
  const nlohmann::json s = again.summary(id);
  EXPECT_EQ(status_of(s), "finished");
  EXPECT_EQ(s.at("iteration"), 2);
  EXPECT_EQ(s.at("affordance"), "push");
  const auto maps = again.latest_maps(id);
  ASSERT_TRUE(maps);
  EXPECT_EQ(maps->iteration(), 1);  // the scene kept (every 5th from the first)
  EXPECT_EQ(again.latest_maps(id), maps);  // rebuilt once, then kept

  again.remove(id, "test");
  EXPECT_EQ(refusal([&] { again.summary(id); }).first, CommandError::Kind::not_found);
  std::lock_guard<std::mutex> lock(hub.m);
  ASSERT_FALSE(hub.broadcasts.empty());
  EXPECT_EQ(hub.broadcasts.back().at("op"), "deleted");
}

}  // namespace
}  // namespace affmap::server::live
