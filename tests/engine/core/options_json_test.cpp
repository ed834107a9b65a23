// Options' JSON: numbers shown and written as their users wrote them, one
// range message, and the key-by-key reader's messages.

#include "engine/core/options_json.h"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "tests/support/error_message.h"

namespace affmap::core {
namespace {

using testing::message_of;

TEST(OptionsJson, NumbersAreShownWithTheFewestDigitsThatReadBack) {
  EXPECT_EQ(show(0.01f), "0.01");
  EXPECT_EQ(show(static_cast<double>(0.01f)), "0.01");  // a float passed on as a double
  EXPECT_EQ(show(0.1), "0.1");
  EXPECT_EQ(show(100000.0), "100000");
  EXPECT_EQ(show(1e-6), "1e-06");
  EXPECT_EQ(show(-2.5), "-2.5");
  EXPECT_EQ(show(0.0), "0");
  EXPECT_EQ(show(1.0 / 3.0), "0.3333333333333333");
}

TEST(OptionsJson, AFloatIsWrittenAsItsShortestDecimalAndReadsBackTheSame) {
  for (float v : {0.01f, 0.03f, 0.02f, 1e-3f, 0.6f, 123.456f, 7.0f, 1e-7f, 3.4e38f}) {
    const double written = as_written(v);
    EXPECT_EQ(static_cast<float>(written), v) << v;
    const std::string text = nlohmann::json(written).dump();
    EXPECT_EQ(nlohmann::json::parse(text).get<float>(), v) << text;
    EXPECT_LE(text.size(), 10u) << text;  // no 0.009999999776482582
  }
  EXPECT_EQ(nlohmann::json(as_written(0.01f)).dump(), "0.01");
  EXPECT_EQ(as_written(0.1), 0.1);  // doubles and integers pass unchanged
  EXPECT_EQ(as_written(7), 7);
}

TEST(OptionsJson, RangesHaveOneMessage) {
  EXPECT_EQ(message_of([] { check_range("change detector", "distance", 0.6f, 0.005, 0.5); }),
            "change detector option distance must be in [0.005, 0.5], got 0.6");
  EXPECT_EQ(message_of([] { check_range("cmm", "alpha", 0.0, 0.0, 1.0, LowerBound::open); }),
            "cmm option alpha must be in (0, 1], got 0");
  EXPECT_EQ(message_of([] { check_range("x", "y", std::nan(""), 0.0, 1.0); }),
            "x option y must be in [0, 1], got nan");
  EXPECT_EQ(message_of([] { check_range("x", "y", 1.0, 0.0, 1.0); }), "(no error)");
}

struct Sample {
  float f = 1;
  double d = 2;
  int i = 3;
  bool b = false;
  std::string s = "s";
};

std::vector<OptionField> fields(Sample& o) {
  return {{"f", &o.f}, {"d", &o.d}, {"i", OptionField::Integer{&o.i, 0, 10}}, {"b", &o.b}, {"s", &o.s}};
}

TEST(OptionsJson, TheReaderReadsEachKeyAndKeepsTheOthers) {
  Sample o;
  read_options(nlohmann::json::parse(R"({"f": 0.5, "i": 7, "s": "t"})"), "sample", fields(o));
  EXPECT_EQ(o.f, 0.5f);
  EXPECT_EQ(o.d, 2.0);
  EXPECT_EQ(o.i, 7);
  EXPECT_FALSE(o.b);
  EXPECT_EQ(o.s, "t");
}

TEST(OptionsJson, TheReaderNamesWhatIsWrong) {
  Sample o;
  const auto read = [&](const char* text, const std::string& prefix = "") {
    return message_of([&] { read_options(nlohmann::json::parse(text), "sample", fields(o), {}, prefix); });
  };
  EXPECT_EQ(read("[]"), "sample options must be a JSON object");
  EXPECT_EQ(read("3", "noise."), "sample option noise must be a JSON object");
  EXPECT_EQ(read(R"({"f": "x"})"), "sample option f must be a number");
  EXPECT_EQ(read(R"({"i": 1.5})"), "sample option i must be an integer");
  EXPECT_EQ(read(R"({"i": 11})"), "sample option i must be in [0, 10], got 11");
  EXPECT_EQ(read(R"({"b": 1})"), "sample option b must be true or false");
  EXPECT_EQ(read(R"({"s": 1})"), "sample option s must be a string");
  EXPECT_EQ(read(R"({"g": 1})", "noise."), "unknown sample option \"noise.g\" (expected f, d, i, b, s)");
}

TEST(OptionsJson, OtherKeysGoToTheCaller) {
  Sample o;
  int seen = 0;
  const OtherKey other = [&](const std::string& key, const nlohmann::json&) { return key == "extra" && ++seen; };
  read_options(nlohmann::json::parse(R"({"extra": {}, "f": 2})"), "sample", fields(o), other);
  EXPECT_EQ(seen, 1);
  EXPECT_EQ(o.f, 2.0f);
  EXPECT_EQ(message_of([&] {
              read_options(nlohmann::json::parse(R"({"other": 1})"), "sample", fields(o), other, "", "f, extra");
            }),
            "unknown sample option \"other\" (expected f, extra)");
}

TEST(OptionsJson, SeedsAndNamedValuesAreReadToo) {
  std::uint64_t seed = 3;
  std::string mode = "fast";
  const std::vector<OptionField> table = {
      {"seed", &seed}, {"mode", OptionField::Named{[&](const std::string& name) {
                          if (name != "fast" && name != "exact") {
                            throw Error("sample option mode must be \"fast\" or \"exact\", got \"" + name + "\"");
                          }
                          mode = name;
                        }}}};
  read_options(nlohmann::json::parse(R"({"seed": 18446744073709551615, "mode": "exact"})"), "sample", table);
  EXPECT_EQ(seed, 18446744073709551615ULL);
  EXPECT_EQ(mode, "exact");
  const auto read = [&](const char* text) {
    return message_of([&] { read_options(nlohmann::json::parse(text), "sample", table); });
  };
  EXPECT_EQ(read(R"({"seed": -1})"), "sample option seed must be a non-negative integer");
  EXPECT_EQ(read(R"({"seed": 1.5})"), "sample option seed must be a non-negative integer");
  EXPECT_EQ(read(R"({"mode": 2})"), "sample option mode must be a string");
  EXPECT_EQ(read(R"({"mode": "slow"})"), "sample option mode must be \"fast\" or \"exact\", got \"slow\"");
  EXPECT_EQ(mode, "exact");
}

}  // namespace
}  // namespace affmap::core
