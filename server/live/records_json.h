#pragma once
/// @file
/// Stored records as the API shows them (docs/api.md): one sample, one event.

#include <set>

#include <nlohmann/json.hpp>

#include "db/records.h"

namespace affmap::server::live {

/// A sample of GET /api/runs/{id}/samples.
/// @param corrected the ids of the run's samples an operator relabelled
nlohmann::json sample_json(const db::StoredSample& sample, const std::set<db::SampleId>& corrected);

/// An event of GET /api/runs/{id}/events.
nlohmann::json event_json(const db::StoredEvent& event);

}  // namespace affmap::server::live
