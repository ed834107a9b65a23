#include "db/run_status.h"

#include <gtest/gtest.h>

#include "engine/core/error.h"

namespace affmap::db {
namespace {

TEST(RunStatus, NamesRoundTrip) {
  for (RunStatus s : {RunStatus::created, RunStatus::running, RunStatus::paused, RunStatus::finished,
                      RunStatus::stopped, RunStatus::failed, RunStatus::interrupted}) {
    EXPECT_EQ(parse_run_status(to_string(s)), s);
  }
  try {
    parse_run_status("done");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "unknown run status \"done\" (expected created, running, paused, finished, "
                 "stopped, failed or interrupted)");
  }
}

TEST(RunStatus, WhatCanBeginAndWhatCanBeSet) {
  EXPECT_TRUE(can_begin(RunStatus::created));
  EXPECT_TRUE(can_begin(RunStatus::interrupted));
  EXPECT_TRUE(can_begin(RunStatus::stopped));
  EXPECT_TRUE(can_begin(RunStatus::failed));
  EXPECT_FALSE(can_begin(RunStatus::finished));
  EXPECT_FALSE(can_begin(RunStatus::running));

  EXPECT_TRUE(can_set(RunStatus::running, RunStatus::paused));
  EXPECT_TRUE(can_set(RunStatus::paused, RunStatus::running));
  EXPECT_TRUE(can_set(RunStatus::running, RunStatus::finished));
  EXPECT_TRUE(can_set(RunStatus::paused, RunStatus::stopped));
  EXPECT_FALSE(can_set(RunStatus::created, RunStatus::running));
  EXPECT_FALSE(can_set(RunStatus::finished, RunStatus::running));
  EXPECT_FALSE(can_set(RunStatus::running, RunStatus::interrupted));
  EXPECT_FALSE(can_set(RunStatus::stopped, RunStatus::failed));
}

}  // namespace
}  // namespace affmap::db
