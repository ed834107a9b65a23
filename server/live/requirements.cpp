#include "server/live/requirements.h"

#include <utility>

#include "engine/core/error.h"
#include "server/live/command_error.h"

namespace affmap::server::live {

std::vector<RequirementModel> resolve_requirements(const std::map<std::string, RequirementRef>& given,
                                                   const std::vector<std::string>& required,
                                                   const RequirementSources& sources) {
  std::vector<RequirementModel> out;
  for (const std::string& name : required) {
    const std::string field = "config.requirements." + name;
    auto ref = given.find(name);
    if (ref == given.end()) {
      throw invalid_field(field, "affordance requires " + name + ": give {\"run\": ID} (a " + name +
                                     " run of this server) or {\"model\": {model state}}");
    }
    const std::optional<std::int64_t>& run = ref->second.run;
    std::optional<engine::cmm::Model> loaded;
    std::string colour;
    if (!run) {
      try {
        loaded = engine::cmm::Model::from_json(ref->second.model);
      } catch (const Error& e) {
        throw invalid_field(field + ".model", e.what());
      }
      if (sources.presets) {
        for (const auto& [preset, json] : *sources.presets) {
          if (json["affordance"].value("name", "") == name) colour = json["affordance"].value("colour", "");
        }
      }
    } else {
      const std::optional<RequirementSources::RunFacts> facts = sources.run(*run);
      if (!facts) throw invalid_field(field + ".run", "no run " + std::to_string(*run));
      if (facts->affordance != name) {
        throw invalid_field(field + ".run", "run " + std::to_string(*run) + " explores " +
                                                (facts->affordance.empty() ? "no known affordance" : facts->affordance) +
                                                ", not " + name);
      }
      colour = facts->colour;
      loaded = sources.model(*run);
      if (!loaded) throw invalid_field(field + ".run", "run " + std::to_string(*run) + " has no iteration yet");
    }
    out.push_back(RequirementModel{{name, std::move(*loaded)}, colour});
  }
  return out;
}

}  // namespace affmap::server::live
