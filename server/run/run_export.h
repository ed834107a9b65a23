#pragma once
/// @file
/// A stored run as files or one JSON document: what `affmap runs export`
/// writes and what GET /api/runs/{id}/export answers.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/store.h"
#include "server/run/sample_rows.h"

namespace affmap::server {

/// A run's record (metadata and config) as the export writes it.
nlohmann::json stored_run_json(const db::RunInfo& run);
/// An event as the export writes it.
nlohmann::json stored_event_json(const db::StoredEvent& event);

enum class ExportFormat { csv, json };
/// @throw affmap::Error naming the text when it is not csv or json
ExportFormat parse_export_format(const std::string& text);

/// Everything of a run as one JSON object: {"run", "model", "samples",
/// "metrics", "events", "labels"} (what export --format json writes).
/// @throw db::StoreError not_found
nlohmann::json export_json(db::Store& store, db::RunId id);
/// The rows of samples.csv of a stored run: every sample (its label the
/// corrected one) and every iteration that taught nothing, in iteration order.
/// @throw db::StoreError not_found
std::vector<SampleRow> stored_sample_rows(db::Store& store, db::RunId id);
/// samples.csv of a run (as export --format csv writes it).
/// @throw db::StoreError not_found
std::string export_samples_csv(db::Store& store, db::RunId id);

/// Writes a run to files under out_dir (created if missing; files of an
/// earlier export of the same run are replaced):
/// - csv: out_dir/run-ID/ with run.json (metadata and config),
///   samples.csv (the layout of server/run/sample_rows.h, as the headless
///   run wrote it: one row per iteration, learnt or not, labels as
///   corrected, the features exactly),
///   metrics.csv (iteration,name,value; empty value = undefined),
///   events.csv, labels.csv and model.json (the classifier after the last
///   iteration, readable by `affmap cmm predict --model`);
/// - json: out_dir/run-ID.json holding all of the above.
/// @return the files written
/// @throw db::StoreError; affmap::Error when a file cannot be written
std::vector<std::string> export_run(db::Store& store, db::RunId id, ExportFormat format,
                                    const std::string& out_dir);

}  // namespace affmap::server
