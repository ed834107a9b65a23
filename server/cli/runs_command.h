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
#include "server/run/run_export.h"

namespace affmap::server::cli {

/// Adds the `runs` subcommand. The callbacks throw affmap::Error (a
/// db::StoreError for the store's failures); main() reports it.
void add_runs_command(CLI::App& app);

/// One line per run, newest first (or a JSON array with --json).
void list_runs(db::Store& store, bool json, std::ostream& out);

/// A run's metadata, counts, last metrics, corrections and events.
/// @throw db::StoreError not_found
void show_run(db::Store& store, db::RunId id, bool json, std::ostream& out);

}  // namespace affmap::server::cli
