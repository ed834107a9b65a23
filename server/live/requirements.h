#pragma once
/// @file
/// The models a new run requires (lift: push's), as POST /api/runs names
/// them: a run of this server (its model after its last iteration) or a
/// model state; each checked for what it means, refused with the field that
/// names it.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/cmm/model.h"
#include "engine/explore/experiment_config.h"
#include "server/live/run_manager.h"

namespace affmap::server::live {

/// A required affordance's model and the colour of its layer in the new
/// run's affordances map.
struct RequirementModel {
  engine::explore::Requirement requirement;
  std::string colour;
};

/// What resolving needs to know of the server's runs and presets.
struct RequirementSources {
  struct RunFacts {
    std::string affordance;  ///< what the run explores ("" when unknown)
    std::string colour;      ///< its affordance's colour
  };
  /// The run's facts; nullopt when there is no such run.
  std::function<std::optional<RunFacts>(std::int64_t run)> run;
  /// The run's model after its last iteration; nullopt when it has none yet.
  std::function<std::optional<engine::cmm::Model>(std::int64_t run)> model;
  /// The presets' configs (the colour of a model given as a state).
  const std::map<std::string, nlohmann::json>* presets = nullptr;
};

/// One model per name of `required`, in that order, from `given`.
/// @throw CommandError invalid field "config.requirements.NAME" (missing),
///        "….model" (not a model state), "….run" (no such run, a run of
///        another affordance, a run with no iteration yet)
std::vector<RequirementModel> resolve_requirements(const std::map<std::string, RequirementRef>& given,
                                                   const std::vector<std::string>& required,
                                                   const RequirementSources& sources);

}  // namespace affmap::server::live
