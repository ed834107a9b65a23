#pragma once
/// @file
/// `affmap run`: one replication of an experiment, headless.

#include <CLI/App.hpp>

namespace affmap::server::cli {

void add_run_command(CLI::App& app);

/// Adds `resume` to the `runs` subcommand (which must exist already): the
/// same resume as `affmap run --resume ID --db FILE`.
void add_runs_resume_command(CLI::App& app);

}  // namespace affmap::server::cli
