// `affmap cmm` end to end: the real binary on CSV files.

#include <cstdlib>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "tests/support/run_affmap.h"

namespace affmap {
namespace {

using Result = testing::CommandResult;

Result run(const testing::TempDir& dir, const std::string& args) { return testing::run_affmap(dir, args); }

// Two classes in 3-d, separable: effect around (1,1,1), no effect around 0.
std::string stream_csv(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::ostringstream s;
  for (std::size_t i = 0; i < n; ++i) {
    const int label = static_cast<int>(i % 2);
    s << label;
    for (int d = 0; d < 3; ++d) s << ',' << label + noise(rng);
    s << '\n';
  }
  return s.str();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(AffmapCli, HelpAndVersion) {
  testing::TempDir dir;
  const Result help = run(dir, "--help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("cmm"), std::string::npos);
  const Result version = run(dir, "--version");
  EXPECT_EQ(version.code, 0);
  EXPECT_EQ(version.out.rfind("affmap 0.", 0), 0u) << version.out;
  EXPECT_NE(run(dir, "no-such-command").code, 0);
}

TEST(AffmapCli, TrainPrintsOneLinePerSampleThenPredictReadsTheModel) {
  testing::TempDir dir;
  const auto samples = dir.write("s.csv", stream_csv(60, 1));
  const auto queries = dir.write("q.csv", stream_csv(40, 2));
  const Result train = run(dir, "cmm train --samples " + samples + " --queries " + queries +
                                    " --seed 5 --out " + dir.file("model.json"));
  ASSERT_EQ(train.code, 0) << train.err;
  const auto rows = lines(train.out);
  ASSERT_EQ(rows.size(), 61u);
  EXPECT_EQ(rows[0], "iteration,seconds,components_e,components_not_e,balanced_accuracy");
  EXPECT_EQ(rows[1].rfind("1,", 0), 0u);
  // After one sample (no effect only) the model says no effect everywhere: 0.5.
  EXPECT_EQ(rows[1].substr(rows[1].rfind(',') + 1), "0.500000");
  EXPECT_EQ(rows[60].substr(rows[60].rfind(',') + 1), "1.000000");
  EXPECT_EQ(rows[60].rfind("60,", 0), 0u);

  const Result predict = run(dir, "cmm predict --model " + dir.file("model.json") +
                                      " --queries " + queries);
  ASSERT_EQ(predict.code, 0) << predict.err;
  const auto p = lines(predict.out);
  ASSERT_EQ(p.size(), 40u);
  EXPECT_LT(std::stod(p[0]), 0.5);  // row 0 is a no-effect row
  EXPECT_GT(std::stod(p[1]), 0.5);

  const Result all = run(dir, "cmm predict --all --model " + dir.file("model.json") +
                                  " --queries " + queries);
  ASSERT_EQ(all.code, 0);
  EXPECT_EQ(lines(all.out)[0], "probability,confidence,uncertainty,choice_weight");
}

TEST(AffmapCli, BadInputGivesAClearErrorAndExitCode) {
  testing::TempDir dir;
  const auto bad = dir.write("bad.csv", "1,0.5,0.5\n7,0.1,0.1\n");
  const Result r = run(dir, "cmm train --samples " + bad);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(bad + ":2: column 1: label must be 0 or 1, got \"7\""), std::string::npos)
      << r.err;

  const auto good = dir.write("good.csv", stream_csv(10, 3));
  const Result alpha = run(dir, "cmm train --samples " + good + " --alpha 1.5");
  EXPECT_EQ(alpha.code, 1);
  EXPECT_NE(alpha.err.find("cmm option alpha must be in (0, 1), got 1.5"), std::string::npos);

  const auto corrupt = dir.write("model.json", "{\"format\": \"affmap.cmm.model\"");
  const Result predict = run(dir, "cmm predict --model " + corrupt + " --queries " + good);
  EXPECT_EQ(predict.code, 1);
  EXPECT_NE(predict.err.find("cmm model state: not valid JSON"), std::string::npos) << predict.err;

  const Result missing = run(dir, "cmm train --samples " + dir.file("nope.csv"));
  EXPECT_NE(missing.code, 0);
  EXPECT_NE(missing.err.find("nope.csv"), std::string::npos);
}

}  // namespace
}  // namespace affmap
