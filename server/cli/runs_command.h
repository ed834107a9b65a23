#pragma once
/// @file
/// `affmap runs list | show ID | export ID --format csv|json --out DIR |
/// delete ID --yes`: the runs kept in the SQLite store (--db FILE, default
/// affmap.db).

#include <iosfwd>
#include <string>
#include <vector>

#include <CLI/App.hpp>
#include <nlohmann/json.hpp>

#include "db/store.h"

namespace affmap::server::cli {

/// Adds the `runs` subcommand. The callbacks throw affmap::Error (a
/// db::StoreError for the store's failures); main() reports it.
void add_runs_command(CLI::App& app);

/// One line per run, newest first (or a JSON array with --json).
void list_runs(db::Store& store, bool json, std::ostream& out);

/// A run's metadata, counts, last metrics, corrections and events.
/// @throw db::StoreError not_found
void show_run(db::Store& store, db::RunId id, bool json, std::ostream& out);

enum class ExportFormat { csv, json };
/// @throw affmap::Error naming the text when it is not csv or json
ExportFormat parse_export_format(const std::string& text);

/// Everything of a run as one JSON object: {"run", "model", "samples",
/// "metrics", "events", "labels"} (what export --format json writes).
/// @throw db::StoreError not_found
nlohmann::json export_json(db::Store& store, db::RunId id);
/// samples.csv of a run (as export --format csv writes it).
/// @throw db::StoreError not_found
std::string export_samples_csv(db::Store& store, db::RunId id);

/// Writes a run to files under out_dir (created if missing; files of an
/// earlier export of the same run are replaced):
/// - csv: out_dir/run-ID/ with run.json (metadata and config),
///   samples.csv (one row per sample: iteration, ids, label and source,
///   action, outcome, details as JSON, then f0..f{d-1} printed exactly),
///   metrics.csv (iteration,name,value; empty value = undefined),
///   events.csv, labels.csv and model.json (the classifier after the last
///   iteration, readable by `affmap cmm predict --model`);
/// - json: out_dir/run-ID.json holding all of the above.
/// @return the files written
/// @throw db::StoreError; affmap::Error when a file cannot be written
std::vector<std::string> export_run(db::Store& store, db::RunId id, ExportFormat format,
                                    const std::string& out_dir);

}  // namespace affmap::server::cli
