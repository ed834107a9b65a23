#pragma once
/// @file
/// One interaction as a run's files and the API show it: the one layout of
/// samples.csv (written by a headless run as it goes, and by `runs export`
/// from the store, byte for byte the same for the same run) and the one
/// JSON of a sample (GET /api/runs/{id}/samples, the WebSocket, the JSON
/// export).
///
/// samples.csv, one row per iteration, learnt or not:
///   iteration, label (1 effect, 0 no effect, empty when nothing was learnt),
///   source (detector, operator), corrected (1 when an operator relabelled
///   it), bootstrap (1 when drawn by the bootstrap), truth (the target's
///   ground truth, 1/0, empty without one), choice_probability,
///   unreachable_before (targets found unreachable first), target_object
///   (simulator: the object the target lay on), segment, primitive, arm,
///   target_x/y/z, normal_x/y/z, outcome (executed, unreachable, failed),
///   reason, outcome_arm, gripper_opening, shortfall (lift: how far below its
///   lift height the arm stalled, metres), duration, then f0 … f{n-1}, the
///   sample's feature. Numbers are written with the fewest digits that read
///   back exactly.
///
/// The JSON holds the same names, with the label as "effect"/"no_effect",
/// booleans as such, target and normal as [x, y, z], "id" and "created_at"
/// from the store, and "feature" when asked for.

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "db/records.h"
#include "engine/core/action.h"
#include "engine/core/sample.h"
#include "server/run/run.h"

namespace affmap::server {

struct SampleRow {
  std::int64_t iteration = 0;
  core::Action action;
  core::Outcome outcome;
  /// Absent when the interaction taught nothing (unreachable, failed).
  std::optional<core::Sample> sample;
  bool corrected = false;
  bool bootstrap = false;
  std::optional<bool> truth;
  std::optional<double> choice_probability;
  std::optional<int> unreachable_before;
  std::string target_object;
  /// From the store only.
  std::optional<db::SampleId> id;
  std::string created_at;
};

/// The row of an iteration as it happens.
SampleRow sample_row(const IterationReport& report);
/// What the store keeps of a row beyond the sample itself: the sample's
/// details, or the detail of the "not_learnt" event of an iteration
/// without a sample. sample_row() of what it stored gives the row back.
nlohmann::json stored_details(const IterationReport& report);
/// A stored sample's row (its label is the corrected one when corrected).
SampleRow sample_row(const db::StoredSample& stored, bool corrected);
/// The row of a "not_learnt" event (nullopt for any other event).
std::optional<SampleRow> sample_row(const db::StoredEvent& event);

/// @param dimension the feature's dimension (the f columns)
std::string samples_csv_header(std::size_t dimension);
std::string samples_csv_line(const SampleRow& row, std::size_t dimension);
/// A CSV field: quoted when it holds a comma, a quote or a line break.
std::string csv_field(const std::string& text);

nlohmann::json sample_json(const SampleRow& row, bool with_feature);

}  // namespace affmap::server
