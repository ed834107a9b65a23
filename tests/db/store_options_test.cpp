#include "db/store_options.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"

namespace affmap::db {
namespace {

std::string message_of(const nlohmann::json& json) {
  try {
    store_options_from_json(json);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(StoreOptions, DefaultsValidateAndRoundTripThroughJson) {
  StoreOptions o;
  EXPECT_NO_THROW(o.validate());
  o.snapshot_every = 25;
  o.mark_interrupted = false;
  const StoreOptions back = store_options_from_json(to_json(o));
  EXPECT_EQ(back.snapshot_every, 25);
  EXPECT_FALSE(back.mark_interrupted);
  EXPECT_EQ(back.busy_timeout_ms, o.busy_timeout_ms);
}

TEST(StoreOptions, MessagesNameTheFieldAndValue) {
  StoreOptions o;
  o.snapshot_every = 0;
  try {
    o.validate();
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "store option snapshot_every must be in [1, 100000], got 0");
  }
  EXPECT_EQ(message_of({{"busy_timeout_ms", -1}}),
            "store option busy_timeout_ms must be in [0, 600000], got -1");
  EXPECT_EQ(message_of({{"max_page_count", 1}, {"scene_point_stride", 0}}),
            "store option scene_point_stride must be in [1, 1000000], got 0");
  EXPECT_EQ(message_of({{"snapshot_every", "10"}}), "store option snapshot_every must be an integer");
  EXPECT_EQ(message_of({{"mark_interrupted", 1}}),
            "store option mark_interrupted must be true or false");
  EXPECT_EQ(message_of({{"snapshot_evry", 10}}),
            "unknown store option \"snapshot_evry\" (expected busy_timeout_ms, snapshot_every, "
            "compress_above, scene_every, scene_point_stride, max_page_count, mark_interrupted)");
  EXPECT_EQ(message_of(nlohmann::json::array()), "store options must be a JSON object");
}

}  // namespace
}  // namespace affmap::db
