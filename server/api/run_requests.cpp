#include "server/api/run_requests.h"

#include <cstdint>

#include "server/api/api_error.h"
#include "server/api/json_input.h"

namespace affmap::server::api {

live::CreateRequest parse_create_request(const nlohmann::json& body) {
  live::CreateRequest request;
  Fields f(body);
  request.preset = f.string("preset", 1, 200);
  if (const nlohmann::json* config = f.object("config")) request.config = *config;
  request.name = f.string("name", 1, 200);
  request.tags = f.strings("tags", 32, 1, 64);
  request.notes = f.string("notes", 0, 64 * 1024);
  request.start = f.boolean("start").value_or(false);
  f.finish();
  if (!request.config.is_object() || !request.config.contains("requirements")) return request;
  const nlohmann::json& requirements = request.config["requirements"];
  if (!requirements.is_object()) {
    throw invalid_field("config.requirements",
                        "must be an object: {\"push\": {\"run\": ID}} or {\"push\": {\"model\": {...}}}, got " +
                            type_name(requirements));
  }
  for (const auto& [name, value] : requirements.items()) {
    const std::string field = "config.requirements." + name;
    Fields r(value, field);
    live::RequirementRef ref;
    ref.run = r.integer("run", 1, INT64_MAX);
    const nlohmann::json* model = r.object("model");
    r.finish();
    if (ref.run.has_value() == (model != nullptr)) throw invalid_field(field, "give exactly one of run and model");
    if (model) ref.model = *model;
    request.requirements[name] = std::move(ref);
  }
  return request;
}

}  // namespace affmap::server::api
