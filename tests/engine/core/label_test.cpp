#include "engine/core/label.h"

#include <gtest/gtest.h>

#include "engine/core/error.h"

namespace affmap::core {
namespace {

TEST(Label, IntegersAreThoseOfFiles) {
  EXPECT_EQ(to_int(Label::effect), 1);
  EXPECT_EQ(to_int(Label::no_effect), 0);
  EXPECT_EQ(label_from_int(1), Label::effect);
  EXPECT_EQ(label_from_int(0), Label::no_effect);
  EXPECT_EQ(opposite(Label::effect), Label::no_effect);
}

TEST(Label, RejectsOtherValuesNamingThem) {
  try {
    label_from_int(2);
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "label must be 0 (no effect) or 1 (effect), got 2");
  }
  EXPECT_THROW(parse_label("yes"), Error);
  EXPECT_EQ(parse_label("effect"), Label::effect);
  EXPECT_EQ(parse_label("0"), Label::no_effect);
}

TEST(LabelSource, NamesRoundTrip) {
  for (LabelSource s : {LabelSource::detector, LabelSource::operator_, LabelSource::bootstrap}) {
    EXPECT_EQ(parse_label_source(to_string(s)), s);
  }
  EXPECT_THROW(parse_label_source("robot"), Error);
}

}  // namespace
}  // namespace affmap::core
