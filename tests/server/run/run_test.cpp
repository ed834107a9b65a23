// The run's wiring against a fake robot and a scripted scene.

#include "server/run/run.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "engine/core/error.h"
#include "server/run/csv_outputs.h"
#include "tests/support/error_message.h"
#include "tests/support/temp_dir.h"

namespace affmap::server {
namespace {

using engine::explore::Scene;
constexpr std::size_t kSegments = 10;

// Segments 5..9 afford the effect; the first feature says so.
Scene describe(core::Observation observation) {
  Scene scene;
  scene.segmentation.segments.resize(kSegments);
  scene.features.resize(2, kSegments);
  for (std::size_t i = 0; i < kSegments; ++i) {
    auto& s = scene.segmentation.segments[i];
    s.id = static_cast<std::uint32_t>(i);
    s.centroid = Eigen::Vector3f(float(i), 0, 1);
    s.point_indices = {static_cast<std::uint32_t>(i)};
    scene.features(0, static_cast<Eigen::Index>(i)) = (i >= 5 ? 0.8f : 0.2f) + 0.003f * float(i);
    scene.features(1, static_cast<Eigen::Index>(i)) = 0.5f + 0.002f * float(i);
  }
  scene.observation = std::move(observation);
  return scene;
}

class FakeRobot final : public robot::Robot {
 public:
  std::set<std::uint32_t> unreachable;
  int observations = 0, executions = 0;
  bool can_wait = true;
  double waited = 0;
  /// Set while a truth is being taken: counts the robot's calls meanwhile.
  const std::atomic<bool>* truth_busy = nullptr;
  int calls_during_truth = 0;

  core::Observation observe() override {
    if (truth_busy && *truth_busy) ++calls_during_truth;
    core::Observation o;
    o.stamp = ++observations;
    o.cloud.width = kSegments;
    o.cloud.points.resize(kSegments);
    for (std::size_t i = 0; i < kSegments; ++i) o.cloud.labels.push_back(i >= 5 ? 1 : 0);
    return o;
  }
  core::Outcome execute(const core::Action& action) override {
    if (truth_busy && *truth_busy) ++calls_during_truth;
    ++executions;
    core::Outcome out;
    if (unreachable.count(action.segment_id)) {
      out.status = core::OutcomeStatus::unreachable;
      out.reason = "out of the arm's reach";
    }
    return out;
  }
  bool wait(double seconds) override {
    if (can_wait) waited += seconds;
    return can_wait;
  }
  std::string name() const override { return "fake"; }
};

// Test double: reads the script's truth (real detectors see only clouds).
class ScriptedDetector final : public engine::explore::EffectDetector {
 public:
  engine::explore::Detection detect(const engine::explore::EffectEvidence& e) override {
    EXPECT_TRUE(e.before.observation.cloud.labels.empty());
    EXPECT_TRUE(e.after.cloud.labels.empty());
    return engine::explore::Detection::of(e.target.id >= 5);
  }
};

// Truth from the labels the fake robot attaches (1 = affords).
std::vector<std::uint8_t> truth(const core::Cloud& cloud, const std::vector<std::uint32_t>& labels) {
  EXPECT_EQ(labels.size(), cloud.size());
  return std::vector<std::uint8_t>(labels.begin(), labels.end());
}

// Awaits the robot's observation number `ready_at` (its stamp) before acting.
class AwaitingDetector final : public engine::explore::EffectDetector {
 public:
  explicit AwaitingDetector(double ready_at, double max_seconds = 10.0)
      : ready_at_(ready_at), max_seconds_(max_seconds) {}
  engine::explore::Detection detect(const engine::explore::EffectEvidence& e) override {
    acted_on.push_back(e.before.observation.stamp);
    return engine::explore::Detection::of(e.target.id >= 5);
  }
  std::optional<engine::explore::Wait> wait_before(const core::Observation& before) override {
    if (before.stamp >= ready_at_) return std::nullopt;
    return engine::explore::Wait{"observation " + std::to_string(ready_at_), 1.0, max_seconds_};
  }
  std::vector<double> acted_on;

 private:
  double ready_at_, max_seconds_;
};

struct Fixture {
  FakeRobot* robot = nullptr;
  std::unique_ptr<Run> run;
};

Fixture make(std::unique_ptr<engine::explore::EffectDetector> detector = std::make_unique<ScriptedDetector>(),
             std::set<std::uint32_t> unreachable = {}, TruthFunction truth_of = truth, RunLimits limits = {}) {
  auto robot = std::make_unique<FakeRobot>();
  robot->unreachable = std::move(unreachable);
  Fixture f;
  f.robot = robot.get();
  engine::explore::AffordanceSpec spec;
  spec.name = "push";
  engine::cmm::Options classifier;
  classifier.initial_variance = 1e-4;
  auto explorer = std::make_unique<engine::explore::Explorer>(
      spec, engine::explore::ExplorationOptions{}, classifier, 2, describe, std::move(detector),
      std::vector<engine::explore::Requirement>{}, 3);
  f.run = std::make_unique<Run>(std::move(robot), std::move(explorer), std::move(truth_of), limits);
  return f;
}

class Recorder final : public RunListener {
 public:
  std::vector<std::int64_t> iterations;
  void on_iteration(const IterationReport& r, const engine::explore::Explorer&) override {
    iterations.push_back(r.interaction.iteration);
  }
};

/// Which robot calls the run's thread waited in, as its listeners hear it.
class RobotTimeRecorder final : public RunListener {
 public:
  explicit RobotTimeRecorder(const FakeRobot& robot) : robot_(robot) {}
  std::vector<std::string> calls;
  void on_iteration(const IterationReport&, const engine::explore::Explorer&) override { calls.push_back("iteration"); }
  void on_robot(bool waiting) override {
    // Told before the call (the robot has not counted it yet) and after.
    calls.push_back(std::string(waiting ? "begin" : "end") + " e" + std::to_string(robot_.executions) + " w" +
                    std::to_string(static_cast<int>(robot_.waited)));
  }

 private:
  const FakeRobot& robot_;
};

TEST(Run, StepsObserveActObserveAndTellListenersInOrder) {
  Fixture f = make();
  Recorder recorder;
  f.run->add_listener(&recorder);
  std::optional<IterationReport> report;
  for (int i = 1; i <= 20; ++i) {
    report = f.run->step();
    ASSERT_TRUE(report);
    EXPECT_EQ(report->interaction.iteration, i);
    EXPECT_EQ(report->samples_effect + report->samples_no_effect, static_cast<std::size_t>(i));
    ASSERT_TRUE(report->quality);
  }
  // Truth from the robot's labels: segments 5..9. Learnt by now.
  ASSERT_TRUE(report->quality->balanced_accuracy);
  EXPECT_GT(*report->quality->balanced_accuracy, 0.8);
  EXPECT_EQ(recorder.iterations.size(), 20u);
  EXPECT_EQ(recorder.iterations.back(), 20);
  EXPECT_EQ(f.robot->executions, 20);
  EXPECT_EQ(f.robot->observations, 40);  // before and after each action
}

TEST(Run, UnreachableTargetsAreSkippedWithinTheIteration) {
  Fixture f = make(std::make_unique<ScriptedDetector>(), {0, 1, 2, 3});
  int skipped = 0;
  for (int i = 0; i < 15; ++i) {
    const auto report = f.run->step();
    ASSERT_TRUE(report);
    EXPECT_GE(report->interaction.action.segment_id, 4u);
    skipped += report->unreachable_before;
  }
  EXPECT_EQ(f.robot->executions, 15 + skipped);
}

TEST(Run, NothingReachableIsAClearError) {
  Fixture f = make(std::make_unique<ScriptedDetector>(), {0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
  try {
    f.run->step();
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("no reachable target in 20 consecutive scenes", 0), 0u)
        << e.what();
  }
}

TEST(Run, TruthIsTakenOffTheRunsThreadAndNeverWhileTheRobotIsCalled) {
  std::atomic<bool> busy{false};
  std::vector<std::thread::id> threads;
  auto slow_truth = [&](const core::Cloud& cloud, const std::vector<std::uint32_t>& labels) {
    busy = true;
    threads.push_back(std::this_thread::get_id());
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::vector<std::uint8_t> out = truth(cloud, labels);
    busy = false;
    return out;
  };
  Fixture f = make(std::make_unique<ScriptedDetector>(), {0, 1}, slow_truth);
  f.robot->truth_busy = &busy;
  std::optional<IterationReport> report;
  for (int i = 0; i < 12; ++i) {
    report = f.run->step();
    ASSERT_TRUE(report);
    ASSERT_TRUE(report->quality);
    EXPECT_GE(report->truth_ms, 5.0);  // the truth's own time, wherever it ran
  }
  EXPECT_EQ(f.robot->calls_during_truth, 0);
  ASSERT_EQ(threads.size(), 12u);  // once per observed scene
  for (const std::thread::id& t : threads) EXPECT_NE(t, std::this_thread::get_id());
  ASSERT_TRUE(report->quality->balanced_accuracy);
  EXPECT_GT(*report->quality->balanced_accuracy, 0.8);  // the truth taken is the one scored
  EXPECT_EQ(f.run->scene_truth().size(), kSegments);
}

TEST(Run, TheTruthAtTargetsIsAskedAtEverySupervoxelsCentroidOnceTheSceneIsSegmented) {
  int per_point_asked = 0;
  auto per_point = [&](const core::Cloud& cloud, const std::vector<std::uint32_t>& labels) {
    ++per_point_asked;
    return truth(cloud, labels);
  };
  Fixture at_targets = make(std::make_unique<ScriptedDetector>(), {}, per_point);
  std::vector<Eigen::Vector3f> asked_at, asked_normals;
  std::size_t answer_size = kSegments;
  // Unlike the points' truth (segments 5..9): the targets at x >= 7.
  at_targets.run->set_target_truth([&](const std::vector<Eigen::Vector3f>& targets,
                                       const std::vector<Eigen::Vector3f>& normals) {
    asked_at = targets, asked_normals = normals;
    std::vector<std::uint8_t> out;
    for (const Eigen::Vector3f& t : targets) out.push_back(t.x() >= 7.0f ? 1 : 0);
    out.resize(answer_size);
    return out;
  });
  Fixture at_points = make();
  for (int i = 1; i <= 10; ++i) {
    const auto a = at_targets.run->step();
    const auto b = at_points.run->step();
    ASSERT_TRUE(a && b);
    // What the run does and learns does not depend on where it is measured.
    EXPECT_EQ(a->interaction.action.segment_id, b->interaction.action.segment_id);
    ASSERT_TRUE(a->interaction.sample && b->interaction.sample);
    EXPECT_EQ(a->interaction.sample->label, b->interaction.sample->label);
    ASSERT_TRUE(a->quality && a->target_truth);
    EXPECT_EQ(*a->target_truth, a->interaction.action.segment_id >= 7);
    std::vector<bool> expected;
    for (std::size_t k = 0; k < kSegments; ++k) expected.push_back(k >= 7);
    const auto quality = engine::explore::soft_quality(at_targets.run->explorer().relevance(), expected);
    EXPECT_EQ(a->quality->balanced_accuracy, quality.balanced_accuracy);
    EXPECT_NE(a->quality->balanced_accuracy, b->quality->balanced_accuracy);
  }
  EXPECT_EQ(per_point_asked, 0);
  const auto& segments = at_targets.run->explorer().scene().segmentation.segments;
  ASSERT_EQ(asked_at.size(), kSegments);
  for (std::size_t k = 0; k < kSegments; ++k) {
    EXPECT_EQ(asked_at[k], segments[k].centroid);
    EXPECT_EQ(asked_normals[k], segments[k].normal);
  }
  EXPECT_EQ(at_targets.run->scene_truth().size(), kSegments);
  EXPECT_EQ(at_targets.run->segment_truth(segments[8]), 1.0);
  EXPECT_EQ(at_targets.run->segment_truth(segments[5]), 0.0);
  EXPECT_EQ(at_points.run->segment_truth(segments[5]), 1.0);
  answer_size = 3;
  EXPECT_EQ(testing::message_of([&] { at_targets.run->step(); }), "the target truth gave 3 values for 10 supervoxels");
}

TEST(Run, TakesTheTruthEveryNIterationsAndAtTheLastLearningTheSame) {
  int asked = 0;
  auto counted = [&](const core::Cloud& cloud, const std::vector<std::uint32_t>& labels) {
    ++asked;
    return truth(cloud, labels);
  };
  RunLimits limits;
  limits.metrics_every = 3;
  limits.last_iteration = 10;
  Fixture sparse = make(std::make_unique<ScriptedDetector>(), {}, counted, limits);
  Fixture every = make();
  std::vector<std::int64_t> measured;
  for (int i = 1; i <= 10; ++i) {
    const auto a = sparse.run->step();
    const auto b = every.run->step();
    ASSERT_TRUE(a && b);
    // What the run does and learns does not depend on when it is measured.
    EXPECT_EQ(a->interaction.action.segment_id, b->interaction.action.segment_id);
    ASSERT_TRUE(a->interaction.sample && b->interaction.sample);
    EXPECT_EQ(a->interaction.sample->label, b->interaction.sample->label);
    EXPECT_EQ(a->quality.has_value(), a->target_truth.has_value());
    if (a->quality) {
      measured.push_back(i);
      EXPECT_EQ(a->quality->balanced_accuracy, b->quality->balanced_accuracy);
    }
  }
  EXPECT_EQ(measured, (std::vector<std::int64_t>{3, 6, 9, 10}));
  EXPECT_EQ(asked, 4);
  EXPECT_THROW(make(std::make_unique<ScriptedDetector>(), {}, truth, RunLimits{20, 0, 0}), Error);
}

TEST(Run, ATruthThatFailsFailsTheStepBeforeTheRobotActs) {
  int calls = 0;
  auto failing = [&](const core::Cloud& cloud, const std::vector<std::uint32_t>& labels) {
    if (++calls == 2) throw Error("the ground truth on the truth topic has 3 points, the cloud 10");
    return truth(cloud, labels);
  };
  Fixture f = make(std::make_unique<ScriptedDetector>(), {}, failing);
  ASSERT_TRUE(f.run->step());
  try {
    f.run->step();
    FAIL() << "the truth's error was lost";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "the ground truth on the truth topic has 3 points, the cloud 10");
  }
  EXPECT_EQ(f.robot->executions, 1);  // the second scene was never acted on
  EXPECT_EQ(f.robot->observations, 3);
}

TEST(Run, OperatorLabelledIterationsCompleteOnTheAnswer) {
  Fixture f = make(std::make_unique<engine::explore::OperatorDetector>());
  Recorder recorder;
  f.run->add_listener(&recorder);
  EXPECT_FALSE(f.run->step());
  EXPECT_TRUE(f.run->awaiting_label());
  EXPECT_TRUE(recorder.iterations.empty());
  EXPECT_THROW(f.run->step(), Error);
  const IterationReport report = f.run->label(core::Label::effect);
  EXPECT_EQ(report.interaction.sample->source, core::LabelSource::operator_);
  EXPECT_EQ(recorder.iterations, std::vector<std::int64_t>{1});
  EXPECT_THROW(f.run->label(core::Label::effect), Error);
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(Run, WaitsForWhatTheDetectorAwaitsWithinItsBound) {
  {  // ready on the fourth look: three waits of a second
    auto detector = std::make_unique<AwaitingDetector>(4);
    AwaitingDetector* d = detector.get();
    Fixture f = make(std::move(detector));
    const std::optional<IterationReport> report = f.run->step();
    ASSERT_TRUE(report);
    EXPECT_DOUBLE_EQ(report->waited_seconds, 3.0);
    EXPECT_DOUBLE_EQ(f.robot->waited, 3.0);
    EXPECT_EQ(d->acted_on, (std::vector<double>{4}));
    EXPECT_EQ(f.robot->observations, 5);  // four before acting, one after
    // Ready at once the next time: no wait.
    EXPECT_DOUBLE_EQ(f.run->step()->waited_seconds, 0.0);
  }
  {  // never ready within 2.5 s: the robot acts after two waits
    auto detector = std::make_unique<AwaitingDetector>(100, 2.5);
    AwaitingDetector* d = detector.get();
    Fixture f = make(std::move(detector));
    EXPECT_DOUBLE_EQ(f.run->step()->waited_seconds, 2.0);
    EXPECT_EQ(d->acted_on, (std::vector<double>{3}));
  }
  {  // a robot that cannot wait (a recording) acts on what it has
    auto detector = std::make_unique<AwaitingDetector>(4);
    AwaitingDetector* d = detector.get();
    Fixture f = make(std::move(detector));
    f.robot->can_wait = false;
    EXPECT_DOUBLE_EQ(f.run->step()->waited_seconds, 0.0);
    EXPECT_EQ(d->acted_on, (std::vector<double>{1}));
  }
}

TEST(CsvOutputs, OneRowPerIterationWithHeaders) {
  testing::TempDir dir;
  Fixture f = make();
  CsvOutputs outputs(dir.file("out"));
  f.run->add_listener(&outputs);
  for (int i = 0; i < 12; ++i) f.run->step();
  const auto metrics = lines_of(dir.file("out/metrics.csv"));
  const auto samples = lines_of(dir.file("out/samples.csv"));
  ASSERT_EQ(metrics.size(), 13u);
  ASSERT_EQ(samples.size(), 13u);
  EXPECT_EQ(metrics[0].rfind("iteration,precision,recall,balanced_accuracy,", 0), 0u);
  EXPECT_EQ(metrics[12].rfind("12,", 0), 0u);
  EXPECT_EQ(samples[1].rfind("1,", 0), 0u);
  // The label column holds the detector's label of the chosen segment.
  std::stringstream row(samples[5]);
  std::vector<std::string> cells;
  for (std::string c; std::getline(row, c, ',');) cells.push_back(c);
  ASSERT_GE(cells.size(), 23u);
  EXPECT_EQ(cells[1], std::stoi(cells[9]) >= 5 ? "1" : "0");  // label, by the segment
  EXPECT_EQ(cells[2], "detector");
  EXPECT_EQ(cells[5], cells[1]);  // the scripted detector tells the truth
  // The last column is what the metrics cost (the truth of the scene observed).
  const std::string& header = metrics[0];
  EXPECT_EQ(header.substr(header.rfind(',') + 1), "truth_ms");
  const std::string& last = metrics[12];
  EXPECT_EQ(std::count(last.begin(), last.end(), ','), std::count(header.begin(), header.end(), ','));
  EXPECT_GE(std::stod(last.substr(last.rfind(',') + 1)), 0.0);
}

TEST(CsvOutputs, AResumedRunKeepsTheLayoutOfFilesWrittenBeforeTruthMs) {
  testing::TempDir dir;
  const std::string old_header =
      "iteration,precision,recall,balanced_accuracy,samples_effect,samples_no_effect,"
      "components_effect,components_no_effect,segments,describe_ms,score_ms,choose_ms,"
      "detect_ms,learn_ms,observe_ms,execute_ms";
  {
    Fixture f = make();
    CsvOutputs outputs(dir.file("out"));
    f.run->add_listener(&outputs);
    f.run->step();
  }
  // As an older build wrote it: the same rows without the last column.
  const auto written = lines_of(dir.file("out/metrics.csv"));
  {
    std::ofstream out(dir.file("out/metrics.csv"), std::ios::trunc);
    out << old_header << '\n' << written[1].substr(0, written[1].rfind(',')) << '\n';
  }
  Fixture f = make();
  CsvOutputs outputs(dir.file("out"), true);
  f.run->add_listener(&outputs);
  f.run->step();
  const auto metrics = lines_of(dir.file("out/metrics.csv"));
  ASSERT_EQ(metrics.size(), 3u);
  EXPECT_EQ(metrics[0], old_header);
  EXPECT_EQ(std::count(metrics[2].begin(), metrics[2].end(), ','), std::count(old_header.begin(), old_header.end(), ','));
}

}  // namespace
}  // namespace affmap::server

namespace affmap::server {
namespace {

TEST(Run, TellsItsListenersWhenItsThreadWaitsForTheRobot) {
  // The detector awaits observation 3: two waits, then the action.
  Fixture f = make(std::make_unique<AwaitingDetector>(3.0));
  RobotTimeRecorder recorder(*f.robot);
  f.run->add_listener(&recorder);
  ASSERT_TRUE(f.run->step());
  const std::vector<std::string> expected{"begin e0 w0", "end e0 w1", "begin e0 w1", "end e0 w2",
                                          "begin e0 w2", "end e1 w2", "iteration"};
  EXPECT_EQ(recorder.calls, expected);
}

}  // namespace
}  // namespace affmap::server
