// The one layout of a sample: what the store keeps of an iteration gives
// back the row the headless run wrote, learnt or not.

#include "server/run/sample_rows.h"

#include <algorithm>

#include <gtest/gtest.h>

namespace affmap::server {
namespace {

IterationReport report(bool learnt) {
  IterationReport r;
  engine::explore::Interaction& i = r.interaction;
  i.iteration = 7;
  i.action.primitive = core::Primitive::push;
  i.action.target = {0.1f, -0.25f, 0.93f};
  i.action.normal = {0.0f, -1.0f, 0.0f};
  i.action.segment_id = 42;
  i.outcome.arm = core::Arm::right;
  i.outcome.duration = 5.25;
  i.bootstrap = true;
  i.choice_probability = 0.0123;
  if (learnt) {
    core::Sample s;
    s.feature = core::Feature::Constant(4, 0.01f);
    s.label = core::Label::effect;
    i.sample = s;
    i.outcome.gripper_opening = 0.031;
    i.outcome.shortfall = 0.067;
  } else {
    i.outcome.status = core::OutcomeStatus::unreachable;
    i.outcome.reason = "no plan, the arm \"left\" out";
  }
  r.unreachable_before = 2;
  r.target_truth = true;
  r.target_object = "red box, small";
  return r;
}

TEST(SampleRows, AStoredSampleGivesBackTheRowItWasWrittenAs) {
  const IterationReport r = report(true);
  db::StoredSample stored;
  stored.id = 3;
  stored.iteration = 7;
  stored.record = db::SampleRecord{*r.interaction.sample, r.interaction.action, r.interaction.outcome,
                                   stored_details(r)};
  // The store's columns hold no shortfall: it comes back from the details.
  stored.record.outcome.shortfall.reset();
  EXPECT_EQ(samples_csv_line(sample_row(stored, false), 4), samples_csv_line(sample_row(r), 4));
  const std::string line = samples_csv_line(sample_row(r), 4);
  EXPECT_EQ(line,
            "7,1,detector,0,1,1,0.0123,2,\"red box, small\",42,push,automatic,0.1,-0.25,0.93,0,-1,0,executed,,"
            "right,0.031,0.067,5.25,0.01,0.01,0.01,0.01\n");
  const std::string header = samples_csv_header(4);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 24 + 4 - 1);  // 28 columns, as the line
  // Corrected: the stored label is already the operator's.
  EXPECT_EQ(samples_csv_line(sample_row(stored, true), 4).substr(0, 14), "7,1,detector,1");
}

TEST(SampleRows, AnIterationWithoutASampleComesBackFromItsEvent) {
  const IterationReport r = report(false);
  db::StoredEvent event;
  event.event = {"run", "not_learnt", stored_details(r), 7};
  const std::optional<SampleRow> row = sample_row(event);
  ASSERT_TRUE(row);
  EXPECT_EQ(samples_csv_line(*row, 3), samples_csv_line(sample_row(r), 3));
  EXPECT_EQ(samples_csv_line(*row, 3),
            "7,,,0,1,1,0.0123,2,\"red box, small\",42,push,automatic,0.1,-0.25,0.93,0,-1,0,unreachable,"
            "\"no plan, the arm \"\"left\"\" out\",right,,,5.25,,,\n");
  // Other events are not rows; an old store's not_learnt event (outcome,
  // reason and segment only) still is one.
  event.event.kind = "status";
  EXPECT_FALSE(sample_row(event));
  event.event = {"run", "not_learnt", {{"outcome", "failed"}, {"reason", "x"}, {"segment", 5}}, 9};
  const std::optional<SampleRow> old = sample_row(event);
  ASSERT_TRUE(old);
  EXPECT_EQ(old->outcome.status, core::OutcomeStatus::failed);
  EXPECT_EQ(old->action.segment_id, 5u);
  EXPECT_FALSE(old->truth);
}

TEST(SampleRows, TheJsonHasTheColumnsNames) {
  const IterationReport r = report(true);
  const nlohmann::json j = sample_json(sample_row(r), true);
  for (const char* key : {"iteration", "label", "source", "corrected", "bootstrap", "truth", "choice_probability",
                          "unreachable_before", "target_object", "segment", "primitive", "arm", "target", "normal",
                          "outcome", "reason", "outcome_arm", "gripper_opening", "shortfall", "duration", "feature"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["label"], "effect");
  EXPECT_EQ(j["shortfall"], 0.067);
  EXPECT_EQ(j["target"].dump(), "[0.1,-0.25,0.93]");
  EXPECT_EQ(j["feature"].dump(), "[0.01,0.01,0.01,0.01]");
  EXPECT_FALSE(sample_json(sample_row(r), false).contains("feature"));
}

}  // namespace
}  // namespace affmap::server
