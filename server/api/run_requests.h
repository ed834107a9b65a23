#pragma once
/// @file
/// The bodies of the run requests, checked for their shape before the run
/// manager sees them: each mistake is a 400 naming the field.

#include <nlohmann/json.hpp>

#include "server/live/run_manager.h"

namespace affmap::server::api {

/// POST /api/runs: {"preset", "config", "name", "tags", "notes", "start"};
/// "config.requirements" maps each required affordance to {"run": ID} or
/// {"model": {model state}} (exactly one).
/// @throw ApiError 400 naming the field
live::CreateRequest parse_create_request(const nlohmann::json& body);

}  // namespace affmap::server::api
