// A live run's worker (server/live/run_worker.cpp) and what its publisher
// sends (server/live/run_publisher.h), through the run manager without the
// network: operator labels, the label timeout, a relabel queued between
// iterations, and the maps' numbering and shared scenes.

#include <chrono>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/label.h"
#include "server/live/command_error.h"
#include "server/live/run_manager.h"
#include "tests/server/live/manager_support.h"
#include "tests/support/temp_dir.h"

namespace affmap::server::live {
namespace {

using namespace manager_test;

/// A preset push run whose samples an operator labels.
CreateRequest operator_labelled(std::int64_t iterations) {
  CreateRequest r = push(iterations, true);
  r.config["affordance"] = {{"detector", "operator"}};
  return r;
}

/// The hub's "awaiting_label" broadcasts once there are `n` (the summary
/// says awaiting_label just before the prompt goes out), waiting up to 60 s.
std::vector<nlohmann::json> prompts(RecordingHub& hub, std::size_t n) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  std::vector<nlohmann::json> asked = hub.broadcasts_of("awaiting_label");
  while (asked.size() < n && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    asked = hub.broadcasts_of("awaiting_label");
  }
  return asked;
}

TEST(RunWorker, AnOperatorLabelledRunAsksAfterEachActionAndGoesOnWithTheLabel) {
  testing::TempDir dir;
  RecordingHub hub;
  RunManager manager(options(dir), hub);
  const std::int64_t id = manager.create(operator_labelled(2), "test").at("id");
  const std::vector<core::Label> answers = {core::Label::effect, core::Label::no_effect};
  for (std::size_t i = 0; i < answers.size(); ++i) {
    const nlohmann::json waiting =
        wait_for(manager, id, [](const auto& s) { return status_of(s) == "awaiting_label"; });
    const std::int64_t iteration = static_cast<std::int64_t>(i) + 1;
    EXPECT_EQ(waiting.at("iteration"), iteration - 1);
    EXPECT_EQ(waiting.at("awaiting").at("iteration"), iteration) << waiting.dump();
    // Every session is asked, once per action, with the action's target.
    const std::vector<nlohmann::json> asked = prompts(hub, i + 1);
    ASSERT_EQ(asked.size(), i + 1);
    EXPECT_EQ(asked.back().at("run"), id);
    EXPECT_EQ(asked.back().at("iteration"), iteration);
    EXPECT_EQ(asked.back().at("action").at("target").size(), 3u) << asked.back().dump();
    // The answer comes once the labelled iteration is durable.
    Answer answer;
    manager.label(id, answers[i], "ana", answer.reply());
    const nlohmann::json after = answer.get();
    EXPECT_NE(status_of(after), "awaiting_label") << after.dump();
    EXPECT_EQ(after.at("iteration"), iteration);
  }
  const nlohmann::json done = wait_for(manager, id, [](const auto& s) { return status_of(s) == "finished"; });
  EXPECT_EQ(done.at("samples"), (nlohmann::json{{"effect", 1}, {"no_effect", 1}}));
  // A run that awaits nothing takes no label.
  EXPECT_EQ(refusal([&] { manager.label(id, core::Label::effect, "ana", [](nlohmann::json, std::exception_ptr) {}); })
                .first,
            CommandError::Kind::conflict);
}

TEST(RunWorker, NoLabelWithinTheTimeoutPausesTheRunAndResumeAsksAgain) {
  testing::TempDir dir;
  RecordingHub hub;
  ManagerOptions o = options(dir);
  o.label_timeout_s = 0.3;
  RunManager manager(o, hub);
  const std::int64_t id = manager.create(operator_labelled(2), "test").at("id");
  const nlohmann::json paused = wait_for(manager, id, [](const auto& s) { return status_of(s) == "paused"; });
  EXPECT_NE(paused.at("status_reason").get<std::string>().find("no operator label"), std::string::npos)
      << paused.dump();
  EXPECT_EQ(paused.at("iteration"), 0);  // nothing learnt without the label
  Answer resumed;
  manager.resume(id, "test", "", resumed.reply());
  resumed.get();
  wait_for(manager, id, [](const auto& s) { return status_of(s) == "awaiting_label"; });
  // Every session is asked again: one prompt before the pause, one after.
  EXPECT_EQ(prompts(hub, 2).size(), 2u);
  Answer labelled;
  manager.label(id, core::Label::no_effect, "ana", labelled.reply());
  EXPECT_EQ(labelled.get().at("iteration"), 1);
  manager.stop(id, "test", "enough");
  wait_for(manager, id, [](const auto& s) { return status_of(s) == "stopped"; });
}

TEST(RunWorker, ARelabelOfALiveRunIsAppliedBetweenItsIterations) {
  testing::TempDir dir;
  RecordingHub hub;
  RunManager manager(options(dir), hub);
  const std::int64_t id = manager.create(push(200, true), "test").at("id");
  wait_for(manager, id, [](const auto& s) { return s.at("iteration").template get<int>() >= 2; });
  // Turn iteration 1's sample into the other label, whichever it was.
  core::Label flipped = core::Label::effect;
  Answer first;
  manager.relabel(id, 1, flipped, "ana", "seen on the video", first.reply());
  nlohmann::json result;
  if (const auto refused = first.refusal()) {
    ASSERT_EQ(refused->first, CommandError::Kind::conflict) << refused->second;  // already "effect"
    flipped = core::Label::no_effect;
    Answer second;
    manager.relabel(id, 1, flipped, "ana", "seen on the video", second.reply());
    result = second.get();
  } else {
    result = first.result();
  }
  ASSERT_TRUE(result.is_object());
  EXPECT_EQ(result.at("sample").at("iteration"), 1);
  EXPECT_EQ(result.at("sample").at("label"), core::to_string(flipped));
  EXPECT_EQ(result.at("sample").at("corrected"), true);
  EXPECT_EQ(result.at("run").at("id"), id);
  EXPECT_EQ(status_of(result.at("run")), "running");  // the run went on
  // A correction of a missing iteration names it.
  Answer missing;
  manager.relabel(id, 10000, core::Label::effect, "ana", "", missing.reply());
  const auto refused = missing.refusal();
  ASSERT_TRUE(refused) << "relabelled a sample that does not exist: " << missing.result().dump();
  EXPECT_EQ(refused->first, CommandError::Kind::not_found);
  EXPECT_NE(refused->second.find("iteration 10000"), std::string::npos) << refused->second;
  manager.stop(id, "test", "enough");
  wait_for(manager, id, [](const auto& s) { return status_of(s) == "stopped"; });
}

TEST(RunPublisher, CapturesAreNumberedInOrderAndACloudsSceneIsSharedByItsCaptures) {
  testing::TempDir dir;
  RecordingHub hub;
  RunManager manager(options(dir), hub);
  const std::int64_t id = manager.create(push(4, true), "test").at("id");
  wait_for(manager, id, [](const auto& s) { return status_of(s) == "finished"; });
  std::lock_guard<std::mutex> lock(hub.m);
  ASSERT_FALSE(hub.captures.empty());
  // Numbered from 1 with no gap (a gap tells a client it skipped maps).
  for (std::size_t i = 0; i < hub.captures.size(); ++i) {
    EXPECT_EQ(hub.captures[i].run, id);
    EXPECT_EQ(hub.captures[i].sequence, i + 1) << "capture " << i;
    EXPECT_FALSE(hub.captures[i].live);  // a simulator run has no live map
  }
  // Each iteration shows its choice (with the target) and then its end; the
  // two are captures of the one cloud the action was chosen on, so they
  // share their scene, and every iteration's cloud is a new scene.
  std::map<std::int64_t, std::vector<Capture>> by_iteration;
  for (const Capture& c : hub.captures) by_iteration[c.iteration].push_back(c);
  EXPECT_EQ(by_iteration.size(), 4u);
  std::set<std::uint64_t> scenes;
  for (const auto& [iteration, captures] : by_iteration) {
    ASSERT_EQ(captures.size(), 2u) << "iteration " << iteration;
    EXPECT_TRUE(captures.front().target) << "iteration " << iteration;
    EXPECT_EQ(captures.front().scene, captures.back().scene) << "iteration " << iteration;
    scenes.insert(captures.front().scene);
  }
  EXPECT_EQ(scenes.size(), 4u);
  // What the manager serves as the run's newest maps is the last capture.
  const auto latest = manager.latest_maps(id);
  ASSERT_TRUE(latest);
  EXPECT_EQ(latest->sequence(), hub.captures.back().sequence);
}

}  // namespace
}  // namespace affmap::server::live
