#include "server/cli/csv.h"

#include <gtest/gtest.h>

#include "engine/core/error.h"
#include "tests/support/temp_dir.h"

namespace affmap::server::cli {
namespace {

std::string error_of(const std::string& path, std::optional<std::size_t> dim = std::nullopt) {
  try {
    read_labelled_csv(path, dim);
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(Csv, ReadsLabelledRowsSkippingHeaderCommentsAndBlankLines) {
  testing::TempDir dir;
  const auto path = dir.write("s.csv", "label,a,b\n# a comment\n1,0.5,2\n\n0, -1e-3 ,3\r\n");
  const FeatureTable t = read_labelled_csv(path);
  EXPECT_EQ(t.dimension, 2u);
  ASSERT_EQ(t.features.size(), 2u);
  EXPECT_EQ(t.labels[0], core::Label::effect);
  EXPECT_EQ(t.labels[1], core::Label::no_effect);
  EXPECT_FLOAT_EQ(t.features[1][0], -1e-3f);
  EXPECT_FLOAT_EQ(t.features[1][1], 3.0f);
}

TEST(Csv, UnlabelledOrLabelledQueries) {
  testing::TempDir dir;
  EXPECT_TRUE(read_feature_csv(dir.write("q.csv", "1,2\n3,4\n"), 2).labels.empty());
  EXPECT_EQ(read_feature_csv(dir.write("l.csv", "1,1,2\n0,3,4\n"), 2).labels.size(), 2u);
}

TEST(Csv, ErrorsNameFileLineAndColumn) {
  testing::TempDir dir;
  const auto bad_number = dir.write("a.csv", "1,0.5,2\n0,abc,3\n");
  EXPECT_EQ(error_of(bad_number), bad_number + ":2: column 2: \"abc\" is not a number");
  const auto bad_label = dir.write("b.csv", "1,0.5\n2,1\n");
  EXPECT_EQ(error_of(bad_label), bad_label + ":2: column 1: label must be 0 or 1, got \"2\"");
  const auto ragged = dir.write("c.csv", "1,0.5,2\n0,1\n");
  EXPECT_EQ(error_of(ragged), ragged + ":2: expected 3 columns (label and 2 values), got 2");
  const auto nan = dir.write("d.csv", "1,nan,2\n");
  EXPECT_EQ(error_of(nan), nan + ":1: column 2: value nan is not finite (or overflows float32)");
  const auto empty = dir.write("e.csv", "# nothing\n");
  EXPECT_EQ(error_of(empty), empty + ": no data rows");
  const auto wrong_dim = dir.write("f.csv", "1,2,3\n");
  EXPECT_EQ(error_of(wrong_dim, 4), wrong_dim + ":1: expected 5 columns (label and 4 values), got 3");
  EXPECT_EQ(error_of(dir.file("missing.csv")), dir.file("missing.csv") + ": cannot open for reading");
  const auto only_label = dir.write("g.csv", "1\n");
  EXPECT_EQ(error_of(only_label), only_label + ":1: a row needs a label and at least one feature value");
}

}  // namespace
}  // namespace affmap::server::cli
