// The body of POST /api/runs, checked for its shape before the run manager
// sees it: each mistake is a 400 naming the field.

#include "server/api/run_requests.h"

#include <gtest/gtest.h>

#include "server/api/api_error.h"

namespace affmap::server::api {
namespace {

using nlohmann::json;

// The field a 400 names, or "" when the body was accepted.
std::string rejected_field(const json& body) {
  try {
    parse_create_request(body);
    return "";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.status(), 400) << e.what();
    return e.detail().is_object() ? e.detail().value("field", std::string("?")) : "?";
  }
}

TEST(CreateRequest, ReadsEveryField) {
  const live::CreateRequest r = parse_create_request(json::parse(R"({
    "preset": "lift", "name": "lift 1", "tags": ["a", "b"], "notes": "n", "start": true,
    "config": {"iterations": 20, "requirements": {"push": {"run": 3}, "press": {"model": {"format": "x"}}}}
  })"));
  EXPECT_EQ(r.preset, "lift");
  EXPECT_EQ(r.name, "lift 1");
  EXPECT_EQ(r.tags, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(r.notes, "n");
  EXPECT_TRUE(r.start);
  EXPECT_EQ(r.config["iterations"], 20);
  ASSERT_EQ(r.requirements.size(), 2u);
  EXPECT_EQ(r.requirements.at("push").run, 3);
  EXPECT_TRUE(r.requirements.at("push").model.is_null());
  EXPECT_FALSE(r.requirements.at("press").run);
  EXPECT_EQ(r.requirements.at("press").model["format"], "x");
}

TEST(CreateRequest, AnEmptyBodyHasNothingAndDoesNotStart) {
  const live::CreateRequest r = parse_create_request(json::object());
  EXPECT_FALSE(r.preset);
  EXPECT_TRUE(r.config.is_null());
  EXPECT_FALSE(r.start);
  EXPECT_TRUE(r.requirements.empty());
}

TEST(CreateRequest, EachMistakeNamesItsField) {
  EXPECT_EQ(rejected_field(json::parse(R"({"preset": "push"})")), "");
  EXPECT_EQ(rejected_field(json::parse(R"({"presets": "push"})")), "presets");
  EXPECT_EQ(rejected_field(json::parse(R"({"preset": 3})")), "preset");
  EXPECT_EQ(rejected_field(json::parse(R"({"config": [1]})")), "config");
  EXPECT_EQ(rejected_field(json::parse(R"({"tags": ["ok", 2]})")), "tags[1]");
  EXPECT_EQ(rejected_field(json::parse(R"({"start": "yes"})")), "start");
  EXPECT_EQ(rejected_field(json::parse(R"({"config": {"requirements": 3}})")), "config.requirements");
  EXPECT_EQ(rejected_field(json::parse(R"({"config": {"requirements": {"push": {}}}})")),
            "config.requirements.push");
  EXPECT_EQ(rejected_field(json::parse(R"({"config": {"requirements": {"push": {"run": 1, "model": {}}}}})")),
            "config.requirements.push");
  EXPECT_EQ(rejected_field(json::parse(R"({"config": {"requirements": {"push": {"run": 0}}}})")),
            "config.requirements.push.run");
  EXPECT_EQ(rejected_field(json::parse(R"({"config": {"requirements": {"push": {"run": 1, "x": 2}}}})")),
            "config.requirements.push.x");
}

TEST(CommandErrors, BecomeTheirHttpStatus) {
  EXPECT_EQ(api_error(live::invalid_field("config", "bad")).status(), 400);
  EXPECT_EQ(api_error(live::not_found("no run 3")).status(), 404);
  EXPECT_EQ(api_error(live::conflict("run 3 is running")).status(), 409);
  EXPECT_EQ(api_error(live::shutting_down()).status(), 503);
  const ApiError e = api_error(live::invalid_field("config.seed", "must be a number"));
  EXPECT_EQ(e.body(), json::parse(R"({"error": "invalid field",
                                       "detail": {"field": "config.seed", "message": "must be a number"}})"));
}

}  // namespace
}  // namespace affmap::server::api
