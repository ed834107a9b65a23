// append_iteration: what is written, exactly, and what is refused.

#include "db/store.h"

#include <cstring>

#include <gtest/gtest.h>

#include "store_fixture.h"
#include "synthetic_run.h"

namespace affmap::db {
namespace {

using testing::RawDb;
using testing::SyntheticRun;
using testing::TempDir;

struct Begun {
  std::unique_ptr<Store> store;
  RunId id;
};

Begun begun(const TempDir& dir, StoreOptions options = testing::test_options()) {
  Begun b{Store::open(dir.file("a.db"), options), 0};
  b.id = b.store->create_run(testing::new_run(), "test");
  b.store->begin_run(b.id, "test");
  return b;
}

std::uint32_t bits(float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, 4);
  return b;
}

TEST(StoreIteration, SampleMetricsEventsAndStateRoundTripExactly) {
  TempDir dir;
  auto [store, id] = begun(dir);
  SyntheticRun run(3);
  std::vector<IterationRecord> written;
  for (int i = 0; i < 8; ++i) {
    written.push_back(run.step());
    const IterationAck ack = store->append_iteration(id, written.back(), run.model());
    EXPECT_EQ(ack.iteration, i + 1);
    EXPECT_EQ(ack.snapshot_written, i == 0 || i == 4);
  }
  const auto samples = store->samples(id);
  ASSERT_EQ(samples.size(), 7u);  // iteration 6 learned nothing
  std::size_t k = 0;
  for (const IterationRecord& r : written) {
    EXPECT_EQ(store->iteration_state(id, r.iteration), r.state);
    if (!r.sample) continue;
    const StoredSample& s = samples[k++];
    EXPECT_EQ(s.iteration, r.iteration);
    const core::Feature& f = s.record.sample.feature;
    ASSERT_EQ(f.size(), 48);
    for (Eigen::Index d = 0; d < f.size(); ++d) {
      ASSERT_EQ(bits(f[d]), bits(r.sample->sample.feature[d]));
    }
    EXPECT_EQ(s.record.sample.label, r.sample->sample.label);
    EXPECT_EQ(s.record.sample.source, r.sample->sample.source);
    EXPECT_EQ(s.record.action.target, r.sample->action.target);
    EXPECT_EQ(s.record.action.normal, r.sample->action.normal);
    EXPECT_EQ(s.record.action.segment_id, r.sample->action.segment_id);
    EXPECT_EQ(s.record.outcome.duration, 1.5);
    EXPECT_FALSE(s.record.outcome.gripper_opening.has_value());
    EXPECT_EQ(s.record.details, r.sample->details);
  }
  const auto metrics = store->metrics(id);
  ASSERT_EQ(metrics.size(), 8u * 3u);
  EXPECT_EQ(metrics[0].metric.name, "positives");
  EXPECT_EQ(metrics[2].metric.name, "undefined");
  EXPECT_FALSE(metrics[2].metric.value.has_value());
  EXPECT_EQ(metrics[1].metric.value, written[0].metrics[1].value);  // doubles, exactly
  const auto events = store->events(id);
  ASSERT_EQ(events.back().event.kind, "unreachable");
  EXPECT_EQ(events.back().event.iteration, 6);
  EXPECT_EQ(store->run(id).iteration_count, 8);
}

TEST(StoreIteration, SnapshotsAreWrittenEveryKIterationsAndTheFileStaysSmall) {
  TempDir dir;
  StoreOptions options;
  options.snapshot_every = 10;
  auto [store, id] = begun(dir, options);
  SyntheticRun run(5);
  for (int i = 0; i < 45; ++i) store->append_iteration(id, run.step(), run.model());
  RawDb raw(dir.file("a.db"));
  EXPECT_EQ(raw.text("SELECT group_concat(iteration) FROM snapshots"), "1,11,21,31,41");
  // The states (> 4 KiB: the generator alone is 6 KiB) are compressed, in
  // the layout sqlite3's sqlar_uncompress() reads.
  EXPECT_EQ(raw.integer("SELECT count(*) FROM snapshots WHERE length(state) < size"), 5);
  // The sqlite3 shell (which has sqlar_uncompress) reads them back.
  if (std::system("sqlite3 -version >/dev/null 2>&1") != 0) return;
  const std::string out = dir.file("shell.txt");
  const std::string command = "sqlite3 " + dir.file("a.db") +
                              " \"SELECT group_concat(size) || ' ' || group_concat(length("
                              "sqlar_uncompress(state, size))) FROM snapshots\" > " + out;
  ASSERT_EQ(std::system(command.c_str()), 0);
  const std::string sizes = raw.text("SELECT group_concat(size) FROM snapshots");
  EXPECT_EQ(affmap::testing::read_text(out), sizes + " " + sizes + "\n");
}

TEST(StoreIteration, ScenesAreKeptEveryNIterationsDownsampled) {
  TempDir dir;
  StoreOptions options = testing::test_options();
  options.scene_every = 2;
  options.scene_point_stride = 4;
  auto [store, id] = begun(dir, options);
  SyntheticRun run(5);
  core::Cloud cloud;
  for (int i = 0; i < 100; ++i) {
    core::Point p;
    p.x = static_cast<float>(i) * 0.01f;
    p.y = 0.0f;
    p.z = 1.0f;
    p.g = static_cast<std::uint8_t>(i);
    cloud.points.push_back(p);
  }
  cloud.width = 100;
  for (int i = 0; i < 3; ++i) {
    IterationRecord r = run.step();
    r.scene = cloud;
    EXPECT_EQ(store->append_iteration(id, r, run.model()).scene_written, i % 2 == 0);
  }
  EXPECT_FALSE(store->scene(id, 2).has_value());
  const auto scene = store->scene(id, 3);
  ASSERT_TRUE(scene.has_value());
  ASSERT_EQ(scene->size(), 25u);
  EXPECT_EQ(scene->points[3].x, cloud.points[12].x);
  EXPECT_EQ(scene->points[3].g, 12);
}

TEST(StoreIteration, RefusedAppendsWriteNothing) {
  TempDir dir;
  auto [store, id] = begun(dir);
  SyntheticRun run(3);
  store->append_iteration(id, run.step(), run.model());
  const std::string path = dir.file("a.db");
  auto counts = [&] {
    RawDb raw(path);
    return raw.text("SELECT (SELECT count(*) FROM iterations) || ',' || (SELECT count(*) FROM samples)"
                    " || ',' || (SELECT count(*) FROM metrics) || ',' || (SELECT count(*) FROM events)"
                    " || ',' || (SELECT count(*) FROM snapshots)");
  };
  std::string before = counts();
  IterationRecord r = run.step();

  auto expect_invalid = [&](const IterationRecord& record, const engine::cmm::Model& model,
                            const std::string& message) {
    try {
      store->append_iteration(id, record, model);
      ADD_FAILURE() << "accepted";
    } catch (const StoreError& e) {
      EXPECT_EQ(e.kind(), StoreErrorKind::invalid);
      EXPECT_EQ(std::string(e.what()), message);
    }
    EXPECT_EQ(counts(), before);
  };
  IterationRecord wrong = r;
  wrong.iteration = 5;
  expect_invalid(wrong, run.model(), "iteration 5 of run 1: the store expects iteration 2 next");
  engine::cmm::Model stale = SyntheticRun(3).model();
  expect_invalid(r, stale,
                 "iteration 2 of run 1: the model does not match the stored samples (sample 0 "
                 "differs or is missing; was a relabel not applied to the run's model?)");
  IterationRecord nan_metric = r;
  nan_metric.metrics.push_back({"recall", std::nan("")});
  expect_invalid(nan_metric, run.model(),
                 "iteration 2 of run 1: metric \"recall\" is not finite (give no value for an "
                 "undefined metric)");
  IterationRecord twice = r;
  twice.metrics.push_back(twice.metrics.front());
  expect_invalid(twice, run.model(), "iteration 2 of run 1: metric \"positives\" given twice");
  IterationRecord other_sample = r;
  other_sample.sample->sample.feature[0] += 1.0f;
  expect_invalid(other_sample, run.model(),
                 "iteration 2 of run 1: the model's last sample is not this iteration's sample");
  IterationRecord bad_state = r;
  bad_state.state = 3;
  expect_invalid(bad_state, run.model(), "iteration 2 of run 1: state must be a JSON object");

  store->append_iteration(id, r, run.model());  // the right one still goes in
  store->set_status(id, RunStatus::paused, "test");
  before = counts();
  const IterationRecord next = run.step();
  expect_invalid(next, run.model(), "iteration 3 of run 1: the run is paused, not running");
}

}  // namespace
}  // namespace affmap::db
