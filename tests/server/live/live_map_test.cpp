// The live relevance map between actions, against a robot whose camera
// streams views and the scripted scene: what it scores, when it may start,
// which view it takes, and that a run learns the same with it or without.

#include "server/live/live_map.h"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/error.h"
#include "engine/explore/explorer.h"
#include "tests/support/scripted_world.h"

namespace affmap::server::live {
namespace {

using namespace std::chrono_literals;
using engine::explore::Explorer;
using engine::explore::Scene;

/// A camera that streams: the test hands it views; it keeps the latest.
class StreamingRobot final : public robot::Robot {
 public:
  /// The run's observations: scripted scenes 1, 2, ... (stamps).
  core::Observation observe() override { return testing::scripted_observation(++observed_); }
  core::Outcome execute(const core::Action&) override {
    if (execute_time > 0ms) std::this_thread::sleep_for(execute_time);
    return {};
  }
  std::string name() const override { return "streaming"; }
  bool streams_views() const override { return true; }

  /// A new view: scripted scene `stamp`.
  void stream(double stamp) {
    {
      std::lock_guard<std::mutex> lock(m_);
      latest_.sequence += 1;
      latest_.observation = testing::scripted_observation(stamp);
    }
    cv_.notify_all();
  }
  std::uint64_t sequence() const {
    std::lock_guard<std::mutex> lock(m_);
    return latest_.sequence;
  }
  std::optional<View> next_view(std::uint64_t after, double timeout_seconds) override {
    std::unique_lock<std::mutex> lock(m_);
    if (!cv_.wait_for(lock, std::chrono::duration<double>(timeout_seconds),
                      [&] { return latest_.sequence > after; })) {
      return std::nullopt;
    }
    return latest_;
  }

  std::chrono::milliseconds execute_time{0};

 private:
  double observed_ = 0;
  mutable std::mutex m_;
  std::condition_variable cv_;
  View latest_;
};

/// What the live map published, for the test to wait on.
class Published {
 public:
  struct Frame {
    std::uint64_t view;
    std::int64_t iteration;
    double stamp;
    Eigen::VectorXd relevance, choice;
    std::optional<Eigen::Vector3f> target;
    std::size_t samples;
  };
  LiveMap::Publish sink() {
    return [this](const LiveFrame& f) {
      {
        std::lock_guard<std::mutex> lock(m_);
        frames_.push_back({f.view, f.iteration, f.scene.observation.stamp, f.maps.relevance, f.maps.choice, f.target,
                           f.scoring.samples()});
      }
      cv_.notify_all();
    };
  }
  /// Waits up to 5 s for the count-th frame; the frames so far.
  std::vector<Frame> wait_for(std::size_t count, std::chrono::milliseconds within = 5000ms) {
    std::unique_lock<std::mutex> lock(m_);
    cv_.wait_for(lock, within, [&] { return frames_.size() >= count; });
    return frames_;
  }
  std::size_t size() {
    std::lock_guard<std::mutex> lock(m_);
    return frames_.size();
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::vector<Frame> frames_;
};

engine::explore::AffordanceSpec push_spec() {
  engine::explore::AffordanceSpec s;
  s.name = "push";
  return s;
}

std::unique_ptr<Explorer> make_explorer() {
  engine::cmm::Options classifier;
  classifier.initial_variance = 1e-4;
  return std::make_unique<Explorer>(push_spec(), engine::explore::ExplorationOptions{}, classifier, 2,
                                    testing::describe_scripted, std::make_unique<testing::ScriptedDetector>(),
                                    std::vector<engine::explore::Requirement>{}, 3);
}

/// Drives an explorer through `n` scripted iterations.
void learn(Explorer& explorer, int n, double stamp) {
  for (int i = 0; i < n; ++i) {
    explorer.observe(testing::scripted_observation(stamp++));
    ASSERT_TRUE(explorer.next_action());
    ASSERT_TRUE(explorer.outcome(core::Outcome{}, testing::scripted_observation(stamp++)));
  }
}

TEST(LiveMap, ScoresTheNewestViewWithTheRunsClassifierWhileTheRunWaits) {
  StreamingRobot robot;
  auto explorer = make_explorer();
  learn(*explorer, 12, 1);
  Published published;
  LiveMap live(7, robot, testing::describe_scripted, *explorer, published.sink());
  live.busy(false);  // the run's thread waits (a pause)
  robot.stream(500);
  auto frames = published.wait_for(1);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].view, 1u);
  EXPECT_EQ(frames[0].stamp, 500);
  EXPECT_EQ(frames[0].iteration, 13);
  EXPECT_EQ(frames[0].samples, 12u);
  // Exactly what the explorer would give that scene.
  explorer->observe(testing::scripted_observation(500));
  EXPECT_EQ(frames[0].relevance, explorer->relevance());
  EXPECT_EQ(frames[0].choice, explorer->choice_distribution());
  EXPECT_FALSE(frames[0].target);
  // The sink has the frame a moment before the live map counts it.
  for (auto deadline = std::chrono::steady_clock::now() + 5s;
       live.stats().published == 0 && std::chrono::steady_clock::now() < deadline;) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(live.stats().published, 1u);
}

TEST(LiveMap, StartsNoViewWhileTheRunComputesAndTakesTheNewestAfter) {
  StreamingRobot robot;
  auto explorer = make_explorer();
  learn(*explorer, 6, 1);
  Published published;
  LiveMap live(1, robot, testing::describe_scripted, *explorer, published.sink());
  // Busy from construction: nothing is scored.
  robot.stream(100);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(published.size(), 0u);
  // The run waits for the robot (an execute): the newest view is scored.
  live.on_robot(true);
  auto frames = published.wait_for(1);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].stamp, 100);
  live.on_robot(false);  // computing again
  for (double stamp : {101, 102, 103}) robot.stream(stamp);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(published.size(), 1u);
  // Waiting again (a pause): only the newest of the three is scored.
  live.busy(false);
  frames = published.wait_for(2);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].stamp, 103);
  EXPECT_EQ(frames[1].view, 4u);
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(published.size(), 2u);  // nothing new to score
  EXPECT_EQ(live.stats().skipped, 2u);
}

TEST(LiveMap, ScoresTheLastViewAgainWhenTheClassifierChanges) {
  StreamingRobot robot;
  auto explorer = make_explorer();
  learn(*explorer, 3, 1);
  Published published;
  LiveMap live(1, robot, testing::describe_scripted, *explorer, published.sink());
  live.busy(false);
  robot.stream(300);
  ASSERT_EQ(published.wait_for(1).size(), 1u);
  learn(*explorer, 9, 10);  // the run learns on (or an operator relabels)
  live.update(*explorer);
  const auto frames = published.wait_for(2);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].view, frames[0].view);  // the same view, rescored
  EXPECT_EQ(frames[1].samples, 12u);
  EXPECT_EQ(frames[1].iteration, 13);
  EXPECT_NE(frames[1].relevance, frames[0].relevance);
  explorer->observe(testing::scripted_observation(300));
  EXPECT_EQ(frames[1].relevance, explorer->relevance());
}

TEST(LiveMap, ShowsTheTargetTheRobotActsOnAndGoesOnAfterAViewItCannotDescribe) {
  StreamingRobot robot;
  auto explorer = make_explorer();
  learn(*explorer, 4, 1);
  Published published;
  // Scene 13 is unusable (a camera's bad frame): the describer throws.
  auto describe = [](core::Observation o) {
    if (o.stamp == 13) throw Error("the cloud has no valid point");
    return testing::describe_scripted(std::move(o));
  };
  LiveMap live(1, robot, describe, *explorer, published.sink());
  core::Action action;
  action.target = Eigen::Vector3f(0.1f, 0.2f, 0.9f);
  live.on_action(action, *explorer);
  live.on_robot(true);
  robot.stream(13);
  for (auto deadline = std::chrono::steady_clock::now() + 5s;
       live.stats().failed == 0 && std::chrono::steady_clock::now() < deadline;) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(live.stats().failed, 1u);
  EXPECT_EQ(published.size(), 0u);
  robot.stream(14);
  const auto frames = published.wait_for(1);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].stamp, 14);
  ASSERT_TRUE(frames[0].target);
  EXPECT_TRUE(frames[0].target->isApprox(action.target));
}

TEST(LiveMap, RefusesARateOutOfRange) {
  LiveMapOptions o;
  o.max_hz = 200;
  try {
    o.validate();
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "live map rate must be 0 (off) or in [0.1, 120] Hz, got 200.000000");
  }
  o.max_hz = 0;
  EXPECT_NO_THROW(o.validate());
}

TEST(LiveMap, DescribesWithTheOrganisedSupervoxelsUnlessToldToUseTheRunsOwn) {
  engine::explore::PerceptionOptions run;
  run.supervoxels.voxel_resolution = 0.01;
  run.supervoxels.seed_resolution = 0.06;
  run.supervoxels.colour_importance = 0.3;
  run.features.fpfh_radius = 0.07;
  run.workspace.min = Eigen::Vector3f(-0.5f, -0.4f, 0.6f);
  run.supervoxels.method = engine::perception::SupervoxelMethod::pcl;  // a run configured with PCL's

  LiveMapOptions o;  // the default: organised
  const engine::explore::PerceptionOptions live = live_perception(run, o);
  EXPECT_EQ(live.supervoxels.method, engine::perception::SupervoxelMethod::organised);
  // Everything else is the run's.
  engine::explore::PerceptionOptions expected = run;
  expected.supervoxels.method = engine::perception::SupervoxelMethod::organised;
  EXPECT_EQ(engine::explore::to_json(live), engine::explore::to_json(expected));

  o.supervoxels = live_supervoxels_from_string("run");
  EXPECT_EQ(engine::explore::to_json(live_perception(run, o)), engine::explore::to_json(run));
  run.supervoxels.method = engine::perception::SupervoxelMethod::organised;
  EXPECT_EQ(live_perception(run, o).supervoxels.method, engine::perception::SupervoxelMethod::organised);

  EXPECT_EQ(live_supervoxels_from_string(to_string(LiveSupervoxels::organised)), LiveSupervoxels::organised);
  try {
    live_supervoxels_from_string("pcl");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "live map supervoxels must be \"organised\" or \"run\", got \"pcl\"");
  }
}

/// The samples a run learnt: target and label of each.
std::vector<std::pair<std::uint32_t, int>> samples_of(server::Run& run, int iterations, LiveMap* live,
                                                      StreamingRobot& robot) {
  std::vector<std::pair<std::uint32_t, int>> out;
  for (int i = 0; i < iterations; ++i) {
    robot.stream(1000 + i);  // the camera streams meanwhile
    if (live) live->busy(true);
    const auto report = run.step();
    if (live) live->busy(false);
    EXPECT_TRUE(report && report->interaction.sample);
    if (report && report->interaction.sample) {
      out.emplace_back(report->interaction.action.segment_id,
                       static_cast<int>(report->interaction.sample->label));
    }
  }
  return out;
}

TEST(LiveMap, ARunLearnsTheSameWithItOrWithout) {
  auto run_it = [](bool with_live, std::size_t* published_count) {
    auto robot = std::make_unique<StreamingRobot>();
    robot->execute_time = 15ms;  // the robot moves: the live map works meanwhile
    StreamingRobot& r = *robot;
    server::Run run(std::move(robot), make_explorer(), {});
    Published published;
    std::unique_ptr<LiveMap> live;
    if (with_live) {
      live = std::make_unique<LiveMap>(1, r, testing::describe_scripted, run.explorer(), published.sink());
      run.add_listener(live.get());
    }
    auto samples = samples_of(run, 40, live.get(), r);
    if (published_count) *published_count = published.size();
    return samples;
  };
  std::size_t published = 0;
  const auto with = run_it(true, &published);
  const auto without = run_it(false, nullptr);
  EXPECT_EQ(with, without);
  EXPECT_EQ(with.size(), 40u);
  EXPECT_GT(published, 0u);  // it did score views while the robot moved
}

}  // namespace
}  // namespace affmap::server::live
